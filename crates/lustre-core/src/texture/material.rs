//! Textured parameters of a material, applied at a shading point.
//!
//! A lobe's model is built once at load time from its constant parameters; the parameters
//! that a texture drives are listed here with that texture. At a shading point
//! [`MaterialTextures::shared`] looks every texture up and compares the values with the
//! thread's previous point: equal, the previous point's material is given again; changed,
//! the lobe's model takes the new values, either in place through the model's typed slots
//! ([`crate::brdf::Brdf::param_slot`], [`crate::brdf::Brdf::set_slot`]: a field assignment, no parameter-set reads,
//! no allocation) or, for a parameter without a slot, from a working copy of the lobe's
//! base [`ParamSet`] through the model's own `build`. A slot's contract is to give the
//! model `build` gives, so a uniform texture gives the constant's model bit for bit and no
//! model needs to know about textures. The loader has already clamped each texture to its
//! parameter's range, so the build sees only valid values; should a model still refuse a
//! combination (a cross-parameter rule), the lobe keeps its load-time model.

use super::{TexPoint, Texture};
use crate::brdf::{Built, ParamError, ParamKind, ParamSet, ParamValue};
use crate::color::texel::TexelSpectrum;
use crate::material::{Lobe, Material};
use crate::spectrum::{ColorMode, FittedRgb, Rgb};
use std::sync::{Arc, Weak};

/// One parameter driven by a texture.
#[derive(Clone, Debug)]
pub struct TexturedParam {
    pub name: String,
    /// `Float` reads channel 0, `Color` all three.
    pub kind: ParamKind,
    pub texture: Texture,
}

/// The textured parameters of one lobe.
#[derive(Clone, Debug)]
pub struct TexturedLobe {
    /// Index into the material's lobes.
    pub lobe: usize,
    /// The model's build function (its `ModelInfo::build`).
    pub build: fn(&ParamSet) -> Result<Built, ParamError>,
    /// The lobe's constant parameters, as given in the scene.
    pub base: ParamSet,
    pub params: Vec<TexturedParam>,
}

/// Every textured parameter of a material.
#[derive(Clone, Debug, Default)]
pub struct MaterialTextures {
    pub lobes: Vec<TexturedLobe>,
}

impl MaterialTextures {
    /// The material as it is at one shading point: the textured lobes' models for the
    /// looked-up values, the others shared (an owned copy of [`MaterialTextures::shared`]).
    pub fn at(textures: &Arc<MaterialTextures>, material: &Material, p: &TexPoint) -> Material {
        (*Self::shared(textures, material, p)).clone()
    }

    /// The material at one shading point, shared with the thread's previous point of the
    /// same material when every textured value there is the same.
    ///
    /// Each thread keeps, per material, the values its textures last gave, per textured
    /// lobe a working copy of the lobe's parameter set, and the point material it last
    /// handed out. A point whose values equal the last ones bit for bit (a uniform image, a
    /// checker's cell, a grid's fill) gets that material again: no build, no allocation.
    /// Otherwise the changed lobes' models take the new values: in place through their
    /// slots when the caller no longer holds the previous point's material (no parameter
    /// set read, no point material assembled), else by their `build` (the loader has
    /// validated everything else) in a newly assembled point material. Either way the
    /// material is the one a rebuild from these values gives, so the bytes do not depend on
    /// the order the points are shaded in.
    pub fn shared(
        textures: &Arc<MaterialTextures>,
        material: &Material,
        p: &TexPoint,
    ) -> Arc<Material> {
        Self::shared_in(textures, material, p, ColorMode::Rgb)
    }

    /// [`MaterialTextures::shared`] for a colour mode: in spectral mode a textured colour
    /// carries its texels' spectra ([`Texture::eval_spectral`]), and a point shares the
    /// previous point's material only when those are equal too.
    pub fn shared_in(
        textures: &Arc<MaterialTextures>,
        material: &Material,
        p: &TexPoint,
        mode: ColorMode,
    ) -> Arc<Material> {
        with_working(textures, material, |w| {
            refresh(w, textures, material, p, mode);
            w.material
                .clone()
                .unwrap_or_else(|| Arc::new(material.clone()))
        })
    }
}

/// A renderer's own store of point materials, for a loop over many points of one thread
/// (a tile): [`MaterialTextures::shared_in`]'s state and rules, without the thread-local
/// look-up, and with the point's material owned by the store and lent rather than shared,
/// so that it always takes changed values in place with no check of a reference count.
#[derive(Default)]
pub struct PointMaterials {
    states: Vec<Slot<Material>>,
}

impl PointMaterials {
    pub fn new() -> PointMaterials {
        PointMaterials::default()
    }

    /// The material at one shading point (the one [`MaterialTextures::shared_in`] gives).
    #[inline]
    pub fn at<'s>(
        &'s mut self,
        textures: &Arc<MaterialTextures>,
        material: &'s Material,
        p: &TexPoint,
        mode: ColorMode,
    ) -> &'s Material {
        let i = find_working(&mut self.states, textures, material);
        let w = &mut self.states[i].1;
        refresh(w, textures, material, p, mode);
        match &w.material {
            Some(m) => m,
            None => material,
        }
    }
}

/// Bring `w.material` up to the values of `textures` at `p`: kept when every value equals
/// the last point's bit for bit, the changed lobes' models updated in place when no one
/// else holds the point material, else a new point material with them rebuilt.
#[inline]
fn refresh<M: HeldMaterial>(
    w: &mut Working<M>,
    textures: &MaterialTextures,
    material: &Material,
    p: &TexPoint,
    mode: ColorMode,
) {
    let spectral = mode == ColorMode::Spectral;
    let fresh = w.material.is_none();
    let mut changed = fresh;
    if !spectral {
        changed |= refresh_rgb(w, textures, p, fresh);
    }
    let lobes = if spectral { &textures.lobes[..] } else { &[] };
    for (tl, wl) in lobes.iter().zip(w.lobes.iter_mut()) {
        for (i, tp) in tl.params.iter().enumerate() {
            let colour = matches!(tp.kind, ParamKind::Color { .. });
            let texel = (colour && spectral).then(|| tp.texture.eval_spectral(p));
            let v = match &texel {
                Some(t) => t.rgb,
                None if colour => tp.texture.eval(p),
                None => [tp.texture.eval_scalar(p), 0.0, 0.0],
            };
            let bits = if colour {
                v.map(f64::to_bits)
            } else {
                [v[0].to_bits(), 0, 0]
            };
            let param = &mut wl.params[i];
            // The spectral blend is large: it is compared and kept only where there
            // is one (a textured colour in spectral mode).
            let same_spectrum = match &texel {
                Some(t) => param.last_spectrum.as_ref() == Some(&t.spectrum),
                None => param.last_spectrum.is_none(),
            };
            if fresh || bits != param.last || !same_spectrum {
                param.last = bits;
                let value = match texel {
                    Some(t) => {
                        param.last_spectrum = Some(t.spectrum.clone());
                        ParamValue::Texel(Arc::new(t))
                    }
                    None => {
                        param.last_spectrum = None;
                        if colour {
                            // Only RGB mode gets here (spectral colours are
                            // texels): no spectra to fit.
                            let rgb = Rgb(v.map(|x| x as f32));
                            ParamValue::Fitted(FittedRgb::rgb_mode(rgb))
                        } else {
                            ParamValue::Float(v[0])
                        }
                    }
                };
                wl.set.values[param.index].1 = value;
                param.changed = true;
                wl.dirty = true;
                changed = true;
            }
        }
    }
    if let (false, Some(_)) = (changed, &w.material) {
        return;
    }
    // The previous point's material, changed in place where no one holds it any
    // more (the usual case: a renderer drops a point's material before the next).
    if let Some(at) = w.material.as_mut() {
        if let Some(only) = at.unique() {
            update_lobes(textures, &mut w.lobes, &mut only.lobes, material);
            return;
        }
    }
    // A new point material: the lobes of the previous one (or of the material),
    // the changed ones rebuilt. The model names are for messages only: a point's
    // material leaves them empty, so that assembling it allocates nothing but the
    // lobe list.
    let from = w.material.as_ref().map_or(material, HeldMaterial::material);
    let mut lobes: Vec<Lobe> = from
        .lobes
        .iter()
        .map(|l| Lobe {
            weight: l.weight,
            brdf: l.brdf.clone(),
            model: String::new(),
        })
        .collect();
    update_lobes(textures, &mut w.lobes, &mut lobes, material);
    let at = M::hold(Material {
        name: String::new(),
        lobes,
        subsurface: material.subsurface.clone(),
        textures: None,
        relief: material.relief.clone(),
    });
    w.material = Some(at);
}

/// [`refresh`]'s comparison of the values with the last point's in RGB mode (no texel
/// spectra to make, compare or keep): true when some value changed.
#[inline]
fn refresh_rgb<M>(
    w: &mut Working<M>,
    textures: &MaterialTextures,
    p: &TexPoint,
    fresh: bool,
) -> bool {
    let mut changed = false;
    for (tl, wl) in textures.lobes.iter().zip(w.lobes.iter_mut()) {
        for (tp, param) in tl.params.iter().zip(wl.params.iter_mut()) {
            let colour = matches!(tp.kind, ParamKind::Color { .. });
            // A scalar reads channel 0 alone (the same bits as `eval`'s channel 0); its
            // other two bit patterns stay 0, as in `refresh`.
            let v = if colour {
                tp.texture.eval(p)
            } else {
                [tp.texture.eval_scalar(p), 0.0, 0.0]
            };
            let bits = v.map(f64::to_bits);
            // Compared word by word in registers: an array comparison loads the words
            // just stored as one wider word, which the CPU cannot forward from the stores.
            let differs =
                (bits[0] ^ param.last[0]) | (bits[1] ^ param.last[1]) | (bits[2] ^ param.last[2]);
            if fresh || differs != 0 || param.last_spectrum.is_some() {
                param.last = bits;
                param.last_spectrum = None;
                if let Some(slot) = wl.set.values.get_mut(param.index) {
                    match (&mut slot.1, colour) {
                        // A scalar's value is a float already after the first point: set
                        // in place (no enum dropped and written whole).
                        (ParamValue::Float(x), false) => *x = v[0],
                        (value, false) => *value = ParamValue::Float(v[0]),
                        (value, true) => {
                            *value =
                                ParamValue::Fitted(FittedRgb::rgb_mode(Rgb(v.map(|x| x as f32))))
                        }
                    }
                }
                param.changed = true;
                wl.dirty = true;
                changed = true;
            }
        }
    }
    changed
}

/// Bring the changed lobes' models up to their working values: each changed value set in
/// place through the model's [`crate::brdf::Brdf::set_slot`] where the model is held by `lobes` alone
/// and has a slot for every changed parameter, else the model's `build` from the working
/// set (which the loader validated), or the load-time model where the model refuses it.
fn update_lobes(
    textures: &MaterialTextures,
    working: &mut [WorkingLobe],
    lobes: &mut [Lobe],
    material: &Material,
) {
    for (tl, wl) in textures.lobes.iter().zip(working.iter_mut()) {
        if !std::mem::take(&mut wl.dirty) {
            continue;
        }
        let Some(lobe) = lobes.get_mut(tl.lobe) else {
            wl.params.iter_mut().for_each(|p| p.changed = false);
            continue;
        };
        let mut in_place = false;
        if let Some(model) = Arc::get_mut(&mut lobe.brdf) {
            in_place = true;
            for p in wl.params.iter().filter(|p| p.changed) {
                let set = p
                    .slot
                    .is_some_and(|slot| model.set_slot(slot, &wl.set.values[p.index].1));
                if !set {
                    in_place = false;
                    break;
                }
            }
        }
        wl.params.iter_mut().for_each(|p| p.changed = false);
        if !in_place {
            lobe.brdf = match (tl.build)(&wl.set) {
                Ok(b) => b.brdf,
                Err(_) => match material.lobes.get(tl.lobe) {
                    Some(l) => l.brdf.clone(),
                    None => lobe.brdf.clone(),
                },
            };
        }
    }
}

/// One thread's working state of one textured parameter.
struct WorkingParam {
    /// Where the parameter is in the lobe's working set.
    index: usize,
    /// The model's slot for it (`Brdf::param_slot` of the load-time model), if any.
    slot: Option<u32>,
    /// The bits of the last value.
    last: [u64; 3],
    /// A textured colour's last spectral blend (spectral mode; `None` otherwise).
    last_spectrum: Option<TexelSpectrum>,
    /// The value changed since the lobe's model was last brought up to date.
    changed: bool,
}

/// One thread's working state of one textured lobe.
struct WorkingLobe {
    /// The lobe's parameters with the textured ones at their last values.
    set: ParamSet,
    params: Vec<WorkingParam>,
    /// Some value changed since the lobe's model was brought up to date.
    dirty: bool,
}

/// One thread's working state of one material.
struct Working<M = Arc<Material>> {
    lobes: Vec<WorkingLobe>,
    /// The point material for the values in `lobes`; `None` before the first point.
    material: Option<M>,
}

/// How a working state holds its point material: shared (`Arc<Material>`, which
/// [`MaterialTextures::shared_in`] hands out, so that it changes in place only where its
/// reference count says the caller has dropped it) or owned (`Material`, which
/// [`PointMaterials`] only lends, so that it is always free to change in place).
trait HeldMaterial {
    fn hold(material: Material) -> Self;
    fn material(&self) -> &Material;
    /// The material, where no one else holds it.
    fn unique(&mut self) -> Option<&mut Material>;
}

impl HeldMaterial for Arc<Material> {
    #[inline]
    fn hold(material: Material) -> Self {
        Arc::new(material)
    }
    #[inline]
    fn material(&self) -> &Material {
        self
    }
    #[inline]
    fn unique(&mut self) -> Option<&mut Material> {
        Arc::get_mut(self)
    }
}

impl HeldMaterial for Material {
    #[inline]
    fn hold(material: Material) -> Self {
        material
    }
    #[inline]
    fn material(&self) -> &Material {
        self
    }
    #[inline]
    fn unique(&mut self) -> Option<&mut Material> {
        Some(self)
    }
}

/// Run `f` on this thread's working state of a material's textured lobes, made on first
/// use. The state is found by the material's address (the last one found is tried first);
/// it holds a `Weak` to the textures, so that address cannot be reused by another material
/// while the state exists.
fn with_working<R>(
    textures: &Arc<MaterialTextures>,
    material: &Material,
    f: impl FnOnce(&mut Working) -> R,
) -> R {
    use std::cell::RefCell;
    thread_local! {
        static WORKING: RefCell<Vec<Slot>> = const { RefCell::new(Vec::new()) };
    }
    WORKING.with(|w| {
        let mut w = w.borrow_mut();
        let i = find_working(&mut w, textures, material);
        f(&mut w[i].1)
    })
}

/// A material's working state and the textures it belongs to.
type Slot<M = Arc<Material>> = (Weak<MaterialTextures>, Working<M>);

/// The index of the working state of a material's textures in `states`, made on first
/// use (the last one made or found is tried first).
#[inline]
fn find_working<M>(
    states: &mut Vec<Slot<M>>,
    textures: &Arc<MaterialTextures>,
    material: &Material,
) -> usize {
    let me = Arc::as_ptr(textures);
    if let Some(i) = states
        .iter()
        .rposition(|(owner, _)| std::ptr::eq(owner.as_ptr(), me))
    {
        return i;
    }
    if states.len() >= 64 {
        states.clear();
    }
    states.push((Arc::downgrade(textures), new_working(textures, material)));
    states.len() - 1
}

/// A material's working state before its first point: every textured parameter has its
/// entry in the lobe's set (the first point writes them all before the first build),
/// found by index after.
#[cold]
fn new_working<M>(textures: &MaterialTextures, material: &Material) -> Working<M> {
    let lobes = textures
        .lobes
        .iter()
        .map(|tl| {
            let mut set = tl.base.clone();
            let model = material.lobes.get(tl.lobe).map(|l| &l.brdf);
            let params = tl
                .params
                .iter()
                .map(|tp| {
                    if set.get(&tp.name).is_none() {
                        set.set(&tp.name, ParamValue::Float(0.0));
                    }
                    let index = set
                        .values
                        .iter()
                        .position(|(n, _)| *n == tp.name)
                        .unwrap_or(0);
                    WorkingParam {
                        index,
                        slot: model.and_then(|m| m.param_slot(&tp.name)),
                        last: [0; 3],
                        last_spectrum: None,
                        changed: false,
                    }
                })
                .collect();
            WorkingLobe {
                set,
                params,
                dirty: true,
            }
        })
        .collect();
    Working {
        lobes,
        material: None,
    }
}

/// A material at one shading point: the material itself where it has no textures, else
/// the point material of [`MaterialTextures::shared`].
#[derive(Clone, Debug)]
pub enum PointMaterial<'a> {
    Uniform(&'a Material),
    Textured(Arc<Material>),
}

impl std::ops::Deref for PointMaterial<'_> {
    type Target = Material;
    #[inline]
    fn deref(&self) -> &Material {
        match self {
            PointMaterial::Uniform(m) => m,
            PointMaterial::Textured(m) => m,
        }
    }
}

impl AsRef<Material> for PointMaterial<'_> {
    #[inline]
    fn as_ref(&self) -> &Material {
        self
    }
}

impl PointMaterial<'_> {
    /// An owned copy (a clone of the material's lobe list).
    pub fn into_owned(self) -> Material {
        match self {
            PointMaterial::Uniform(m) => m.clone(),
            PointMaterial::Textured(m) => Arc::try_unwrap(m).unwrap_or_else(|m| (*m).clone()),
        }
    }
}

impl Material {
    /// This material at a shading point: itself when it has no textures (no copy made),
    /// else the material with its textured lobes' models for the values there.
    #[inline]
    pub fn at_point(&self, p: &TexPoint) -> PointMaterial<'_> {
        self.at_point_in(p, ColorMode::Rgb)
    }

    /// [`Material::at_point`] for a colour mode: in spectral mode textured colours carry
    /// their texels' precomputed spectra, so nothing is upsampled at the point. (In RGB mode
    /// the two are the same; a spectral render that calls `at_point` still renders right,
    /// its textured colours upsampled from RGB by the coefficient table per evaluation.)
    #[inline]
    pub fn at_point_in(&self, p: &TexPoint, mode: ColorMode) -> PointMaterial<'_> {
        match &self.textures {
            None => PointMaterial::Uniform(self),
            Some(t) => PointMaterial::Textured(MaterialTextures::shared_in(t, self, p, mode)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf::{Brdf, EvalContext, LobeFlags};
    use crate::math::{Vec2, Vec3};
    use crate::spectrum::Spectrum;
    use crate::texture::{Filter, UvTransform};
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A grey Lambertian whose albedo is the parameter `a`.
    #[derive(Debug)]
    struct Grey(f64);

    impl Brdf for Grey {
        fn eval(&self, _: Vec3, _: Vec3, _: &EvalContext) -> Spectrum {
            Spectrum::splat(self.0 as f32 / std::f32::consts::PI)
        }
        fn lobes(&self) -> LobeFlags {
            LobeFlags::DIFFUSE
        }
    }

    static BUILDS: AtomicUsize = AtomicUsize::new(0);

    fn build(p: &ParamSet) -> Result<Built, ParamError> {
        BUILDS.fetch_add(1, Ordering::SeqCst);
        match p.get("a") {
            Some(ParamValue::Float(a)) => Ok(Built::new(Grey(*a))),
            _ => Ok(Built::new(Grey(0.5))),
        }
    }

    fn textured(texture: Texture) -> Material {
        let mut m = Material::single("m", "grey", Arc::new(Grey(0.5)));
        m.textures = Some(Arc::new(MaterialTextures {
            lobes: vec![TexturedLobe {
                lobe: 0,
                build,
                base: ParamSet::new(),
                params: vec![TexturedParam {
                    name: "a".into(),
                    kind: ParamKind::Float { min: 0.0, max: 1.0 },
                    texture,
                }],
            }],
        }));
        m
    }

    fn albedo(m: &Material) -> f32 {
        m.eval(Vec3::Z, Vec3::Z, &EvalContext::RGB)[0] * std::f32::consts::PI
    }

    #[test]
    fn points_with_the_same_values_share_one_point_material_and_one_build() {
        // A checker of 0.2 and 0.7: points of one cell share the material; a cell change
        // builds once and gives the cell's value.
        let m = textured(Texture::Checker {
            a: Box::new(Texture::constant([0.2; 3])),
            b: Box::new(Texture::constant([0.7; 3])),
            transform: UvTransform::default(),
            filter: Filter::Bilinear,
        });
        let at = |u: f32| match m.at_point(&TexPoint::at(Vec2::new(u, 0.5))) {
            PointMaterial::Textured(a) => a,
            PointMaterial::Uniform(_) => panic!("a textured material read as uniform"),
        };
        let before = BUILDS.load(Ordering::SeqCst);
        let (a, b) = (at(0.25), at(0.5));
        assert!(
            Arc::ptr_eq(&a, &b),
            "two points of one cell got two materials"
        );
        let c = at(1.5);
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(BUILDS.load(Ordering::SeqCst) - before, 2);
        assert!((albedo(&a) - 0.2).abs() < 1e-6 && (albedo(&c) - 0.7).abs() < 1e-6);
        // Back to the first cell: rebuilt with its value (the state holds the last only).
        assert!((albedo(&at(0.75)) - 0.2).abs() < 1e-6);
        // The owned copy is the same material.
        let owned = m.at_point(&TexPoint::at(Vec2::new(1.25, 0.5))).into_owned();
        assert!((albedo(&owned) - 0.7).abs() < 1e-6);
    }

    /// [`Grey`] with its albedo in a slot.
    #[derive(Debug)]
    struct SlotGrey(f64);

    impl Brdf for SlotGrey {
        fn eval(&self, _: Vec3, _: Vec3, _: &EvalContext) -> Spectrum {
            Spectrum::splat(self.0 as f32 / std::f32::consts::PI)
        }
        fn lobes(&self) -> LobeFlags {
            LobeFlags::DIFFUSE
        }
        fn param_slot(&self, name: &str) -> Option<u32> {
            (name == "a").then_some(7)
        }
        fn set_slot(&mut self, slot: u32, value: &ParamValue) -> bool {
            match (slot, value) {
                (7, ParamValue::Float(a)) => self.0 = *a,
                _ => return false,
            }
            true
        }
    }

    /// A `slot_grey` material whose albedo `a` is a checker of 0.2 and 0.7, built by `build`.
    fn checker_of_greys(build: fn(&ParamSet) -> Result<Built, ParamError>) -> Material {
        let mut m = Material::single("m", "slot_grey", Arc::new(SlotGrey(0.5)));
        m.textures = Some(Arc::new(MaterialTextures {
            lobes: vec![TexturedLobe {
                lobe: 0,
                build,
                base: ParamSet::new(),
                params: vec![TexturedParam {
                    name: "a".into(),
                    kind: ParamKind::Float { min: 0.0, max: 1.0 },
                    texture: Texture::Checker {
                        a: Box::new(Texture::constant([0.2; 3])),
                        b: Box::new(Texture::constant([0.7; 3])),
                        transform: UvTransform::default(),
                        filter: Filter::Bilinear,
                    },
                }],
            }],
        }));
        m
    }

    static SLOT_BUILDS: AtomicUsize = AtomicUsize::new(0);

    fn build_slot_grey(p: &ParamSet) -> Result<Built, ParamError> {
        SLOT_BUILDS.fetch_add(1, Ordering::SeqCst);
        match p.get("a") {
            Some(ParamValue::Float(a)) => Ok(Built::new(SlotGrey(*a))),
            _ => Ok(Built::new(SlotGrey(0.5))),
        }
    }

    #[test]
    fn a_model_with_slots_takes_new_values_in_place_once_the_previous_point_is_dropped() {
        let m = checker_of_greys(build_slot_grey);
        let at = |u: f32| match m.at_point(&TexPoint::at(Vec2::new(u, 0.5))) {
            PointMaterial::Textured(a) => a,
            PointMaterial::Uniform(_) => panic!("a textured material read as uniform"),
        };
        let builds = || SLOT_BUILDS.load(Ordering::SeqCst);
        let before = builds();
        // The first point builds; later cells, each point dropped before the next, only
        // set the slot of that same material.
        let first = at(0.5);
        let (address, albedo_first) = (Arc::as_ptr(&first), albedo(&first));
        drop(first);
        for (u, expect) in [(1.5, 0.7), (2.5, 0.2), (3.5, 0.7)] {
            let a = at(u);
            assert!((albedo(&a) - expect).abs() < 1e-6, "{u}: {}", albedo(&a));
            assert_eq!(Arc::as_ptr(&a), address, "a new material at {u}");
        }
        assert!((albedo_first - 0.2).abs() < 1e-6);
        assert_eq!(builds() - before, 1);
        // A caller that keeps its point's material gets a new one for a new value: built,
        // since the held model must not change under it.
        let held = at(4.5);
        let next = at(5.5);
        assert!(!Arc::ptr_eq(&held, &next));
        assert!((albedo(&held) - 0.2).abs() < 1e-6 && (albedo(&next) - 0.7).abs() < 1e-6);
        assert_eq!(builds() - before, 2);
    }

    /// [`build_slot_grey`] with its own count (tests run in parallel).
    static STORE_BUILDS: AtomicUsize = AtomicUsize::new(0);

    fn build_store_grey(p: &ParamSet) -> Result<Built, ParamError> {
        STORE_BUILDS.fetch_add(1, Ordering::SeqCst);
        match p.get("a") {
            Some(ParamValue::Float(a)) => Ok(Built::new(SlotGrey(*a))),
            _ => Ok(Built::new(SlotGrey(0.5))),
        }
    }

    #[test]
    fn a_tile_s_own_store_gives_the_shared_materials_and_builds_once() {
        // Along a checker of 0.2 and 0.7, the store's material at each point has the
        // albedo the thread-local path gives, and only the first point builds (later cells
        // set the slot in place).
        let m = checker_of_greys(build_store_grey);
        let textures = m.textures.clone().unwrap();
        let mut store = PointMaterials::new();
        let builds = || STORE_BUILDS.load(Ordering::SeqCst);
        let before = builds();
        for i in 0..40 {
            let p = TexPoint::at(Vec2::new(i as f32 * 0.37, 0.5));
            let shared = albedo(&m.at_point(&p));
            let own = albedo(store.at(&textures, &m, &p, ColorMode::Rgb));
            assert_eq!(own.to_bits(), shared.to_bits(), "{i}");
        }
        // One build for the store, one for the thread-local state (the test's shared
        // points are dropped before the next, so they too set the slot in place).
        assert_eq!(builds() - before, 2);
    }
}

//! Textured parameters of a material, applied at a shading point.
//!
//! A lobe's model is built once at load time from its constant parameters; the parameters
//! that a texture drives are listed here with that texture. At a shading point
//! [`MaterialTextures::shared`] looks every texture up, writes the values that changed
//! since the thread's previous point into a working copy of the lobe's base [`ParamSet`]
//! and calls the model's own `build` (or gives the previous point's material again when no
//! value changed): the same code path as a constant parameter, so a uniform texture gives
//! the constant's model bit for bit and no model needs to know about textures. The loader
//! has already clamped each texture to its parameter's range, so the build sees only valid
//! values; should a model still refuse a combination (a cross-parameter rule), the lobe
//! keeps its load-time model.

use super::{TexPoint, Texture};
use crate::brdf::{Brdf, Built, ParamError, ParamKind, ParamSet, ParamValue};
use crate::color::texel::TexelSpectrum;
use crate::material::{Lobe, Material};
use crate::spectrum::ColorMode;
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
    /// lobe a working copy of the lobe's parameter set and the model built from it, and the
    /// point material assembled from those models. A point whose values equal the last ones
    /// bit for bit (a uniform image, a checker's cell, a grid's fill) gets that material
    /// again: no build, no allocation. Otherwise only the changed values are written into
    /// the working sets, the changed lobes' `build` runs directly (the loader has validated
    /// everything else) and a new point material is assembled. Either way the material is
    /// the one a rebuild from these values gives, so the bytes do not depend on the order
    /// the points are shaded in.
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
        let spectral = mode == ColorMode::Spectral;
        with_working(textures, |w| {
            let fresh = w.material.is_none();
            let mut changed = fresh;
            for (tl, wl) in textures.lobes.iter().zip(w.lobes.iter_mut()) {
                for (((tp, last), last_spectrum), &slot) in tl
                    .params
                    .iter()
                    .zip(wl.last.iter_mut())
                    .zip(wl.last_spectrum.iter_mut())
                    .zip(&wl.slots)
                {
                    let colour = matches!(tp.kind, ParamKind::Color { .. });
                    let texel = (colour && spectral).then(|| tp.texture.eval_spectral(p));
                    let v = match &texel {
                        Some(t) => t.rgb,
                        None => tp.texture.eval(p),
                    };
                    let bits = match tp.kind {
                        ParamKind::Color { .. } => v.map(f64::to_bits),
                        _ => [v[0].to_bits(), 0, 0],
                    };
                    let spectrum = texel.as_ref().map(|t| t.spectrum.clone());
                    if fresh || bits != *last || spectrum != *last_spectrum {
                        *last = bits;
                        *last_spectrum = spectrum;
                        let value = match (texel, tp.kind) {
                            (Some(t), _) => ParamValue::Texel(Arc::new(t)),
                            (None, ParamKind::Color { .. }) => ParamValue::Color(v),
                            _ => ParamValue::Float(v[0]),
                        };
                        wl.params.values[slot].1 = value;
                        wl.dirty = true;
                        changed = true;
                    }
                }
            }
            if let (false, Some(m)) = (changed, &w.material) {
                return m.clone();
            }
            // The model names are for messages only: a point's material leaves them empty,
            // so that assembling it allocates nothing but the lobe list.
            let mut lobes: Vec<Lobe> = material
                .lobes
                .iter()
                .map(|l| Lobe {
                    weight: l.weight,
                    brdf: l.brdf.clone(),
                    model: String::new(),
                })
                .collect();
            for (tl, wl) in textures.lobes.iter().zip(w.lobes.iter_mut()) {
                if wl.dirty {
                    wl.dirty = false;
                    wl.model = (tl.build)(&wl.params).ok().map(|b| b.brdf);
                }
                if let (Some(slot), Some(m)) = (lobes.get_mut(tl.lobe), &wl.model) {
                    slot.brdf = m.clone();
                }
            }
            let at = Arc::new(Material {
                name: String::new(),
                lobes,
                subsurface: material.subsurface.clone(),
                textures: None,
                relief: material.relief.clone(),
            });
            w.material = Some(at.clone());
            at
        })
    }
}

/// One thread's working state of one textured lobe.
struct WorkingLobe {
    params: ParamSet,
    /// The bits of each textured parameter's last value.
    last: Vec<[u64; 3]>,
    /// Each textured colour's last spectral blend (spectral mode; `None` otherwise).
    last_spectrum: Vec<Option<TexelSpectrum>>,
    /// Where each textured parameter is in `params.values`.
    slots: Vec<usize>,
    /// Some value changed since `model` was built.
    dirty: bool,
    /// The model built from `params`; `None` before the first point (or where the model
    /// refused the values: the lobe then keeps its load-time model).
    model: Option<Arc<dyn Brdf>>,
}

/// One thread's working state of one material.
struct Working {
    lobes: Vec<WorkingLobe>,
    /// The point material for the values in `lobes`; `None` before the first point.
    material: Option<Arc<Material>>,
}

/// Run `f` on this thread's working state of a material's textured lobes, made on first
/// use. The state is found by the material's address (the last one found is tried first);
/// it holds a `Weak` to the textures, so that address cannot be reused by another material
/// while the state exists.
fn with_working<R>(textures: &Arc<MaterialTextures>, f: impl FnOnce(&mut Working) -> R) -> R {
    use std::cell::RefCell;
    type Slot = (Weak<MaterialTextures>, Working);
    thread_local! {
        static WORKING: RefCell<Vec<Slot>> = const { RefCell::new(Vec::new()) };
    }
    WORKING.with(|w| {
        let mut w = w.borrow_mut();
        let me = Arc::as_ptr(textures);
        let i = match w
            .iter()
            .rposition(|(owner, _)| std::ptr::eq(owner.as_ptr(), me))
        {
            Some(i) => i,
            None => {
                if w.len() >= 64 {
                    w.clear();
                }
                let lobes = textures
                    .lobes
                    .iter()
                    .map(|tl| {
                        // Every textured parameter gets its entry now (the first point
                        // writes them all before the first build), found by index after.
                        let mut params = tl.base.clone();
                        let slots = tl
                            .params
                            .iter()
                            .map(|tp| {
                                if params.get(&tp.name).is_none() {
                                    params.set(&tp.name, ParamValue::Float(0.0));
                                }
                                params
                                    .values
                                    .iter()
                                    .position(|(n, _)| *n == tp.name)
                                    .unwrap_or(0)
                            })
                            .collect();
                        WorkingLobe {
                            params,
                            last: vec![[0; 3]; tl.params.len()],
                            last_spectrum: vec![None; tl.params.len()],
                            slots,
                            dirty: true,
                            model: None,
                        }
                    })
                    .collect();
                w.push((
                    Arc::downgrade(textures),
                    Working {
                        lobes,
                        material: None,
                    },
                ));
                w.len() - 1
            }
        };
        f(&mut w[i].1)
    })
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
    use crate::brdf::{EvalContext, LobeFlags};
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
}

//! Textured parameters of a material, applied at a shading point.
//!
//! A lobe's model is built once at load time from its constant parameters; the parameters
//! that a texture drives are listed here with that texture. At a shading point
//! [`MaterialTextures::at`] looks every texture up, writes the values that changed since
//! the thread's previous point into a working copy of the lobe's base [`ParamSet`] and calls
//! the model's own `build` (or shares the previous point's model when no value changed):
//! the same code path as a constant parameter, so a uniform texture gives the constant's
//! model bit for bit and no model needs to know about textures. The loader has already clamped each texture to its
//! parameter's range, so the build sees only valid values; should a model still refuse a
//! combination (a cross-parameter rule), the lobe keeps its load-time model.

use super::{TexPoint, Texture};
use crate::brdf::{Brdf, Built, ParamError, ParamKind, ParamSet, ParamValue};
use crate::material::{Lobe, Material};
use std::sync::{Arc, Weak};

/// One parameter driven by a texture.
#[derive(Clone, Debug)]
pub struct TexturedParam {
    pub name: String,
    /// `Float` reads channel 0, `Color` all three.
    pub kind: ParamKind,
    pub texture: Texture,
}

impl TexturedParam {
    #[inline]
    fn value(&self, p: &TexPoint) -> ParamValue {
        let v = self.texture.eval(p);
        match self.kind {
            ParamKind::Color { .. } => ParamValue::Color(v),
            _ => ParamValue::Float(v[0]),
        }
    }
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
    /// looked-up values, the others shared.
    ///
    /// Each thread keeps, per textured lobe, a working copy of the lobe's parameter set,
    /// the values it last held and the model built from them. A point whose values equal
    /// the last ones bit for bit (a checker's cell, a mask, a grid's fill) shares that model;
    /// otherwise only the changed values are written into the working set and the model's
    /// `build` runs on it directly (the loader has validated everything else). Either way
    /// the model is the one a rebuild from these values gives, so the bytes do not depend on
    /// the order the points are shaded in.
    pub fn at(textures: &Arc<MaterialTextures>, material: &Material, p: &TexPoint) -> Material {
        // The model names are for messages only: a point's material leaves them empty, so
        // that copying the lobes allocates nothing but the list.
        let mut lobes: Vec<Lobe> = material
            .lobes
            .iter()
            .map(|l| Lobe {
                weight: l.weight,
                brdf: l.brdf.clone(),
                model: String::new(),
            })
            .collect();
        with_working(textures, |working| {
            for (tl, w) in textures.lobes.iter().zip(working.iter_mut()) {
                let Some(slot) = lobes.get_mut(tl.lobe) else {
                    continue;
                };
                let fresh = w.model.is_none();
                let mut changed = fresh;
                for (tp, last) in tl.params.iter().zip(w.last.iter_mut()) {
                    let value = tp.value(p);
                    let bits = match &value {
                        ParamValue::Color(c) => c.map(f64::to_bits),
                        ParamValue::Float(v) => [v.to_bits(), 0, 0],
                        _ => [0; 3],
                    };
                    if fresh || bits != *last {
                        *last = bits;
                        w.params.set(&tp.name, value);
                        changed = true;
                    }
                }
                if changed {
                    w.model = (tl.build)(&w.params).ok().map(|b| b.brdf);
                }
                if let Some(m) = &w.model {
                    slot.brdf = m.clone();
                }
            }
        });
        Material {
            name: String::new(),
            lobes,
            subsurface: material.subsurface.clone(),
            textures: None,
            relief: material.relief.clone(),
        }
    }
}

/// One thread's working state of one textured lobe.
struct WorkingLobe {
    params: ParamSet,
    /// The bits of each textured parameter's last value.
    last: Vec<[u64; 3]>,
    /// The model built from `params`; `None` before the first point (or where the model
    /// refused the values: the lobe then keeps its load-time model).
    model: Option<Arc<dyn Brdf>>,
}

/// Run `f` on this thread's working state of a material's textured lobes, made on first
/// use. The state is found by the material's address; it holds a `Weak` to the textures, so
/// that address cannot be reused by another material while the state exists.
fn with_working<R>(textures: &Arc<MaterialTextures>, f: impl FnOnce(&mut [WorkingLobe]) -> R) -> R {
    use std::cell::RefCell;
    type Slot = (Weak<MaterialTextures>, Vec<WorkingLobe>);
    thread_local! {
        static WORKING: RefCell<Vec<Slot>> = const { RefCell::new(Vec::new()) };
    }
    WORKING.with(|w| {
        let mut w = w.borrow_mut();
        let me = Arc::as_ptr(textures);
        let i = match w
            .iter()
            .position(|(owner, _)| std::ptr::eq(owner.as_ptr(), me))
        {
            Some(i) => i,
            None => {
                if w.len() >= 64 {
                    w.clear();
                }
                let lobes = textures
                    .lobes
                    .iter()
                    .map(|tl| WorkingLobe {
                        params: tl.base.clone(),
                        last: vec![[0; 3]; tl.params.len()],
                        model: None,
                    })
                    .collect();
                w.push((Arc::downgrade(textures), lobes));
                w.len() - 1
            }
        };
        f(&mut w[i].1)
    })
}

impl Material {
    /// This material at a shading point: itself when it has no textures (no copy made),
    /// else the material with its textured lobes' models for the values there.
    pub fn at_point(&self, p: &TexPoint) -> std::borrow::Cow<'_, Material> {
        match &self.textures {
            None => std::borrow::Cow::Borrowed(self),
            Some(t) => std::borrow::Cow::Owned(MaterialTextures::at(t, self, p)),
        }
    }
}

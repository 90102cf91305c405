//! Textured parameters of a material, applied at a shading point.
//!
//! A lobe's model is built once at load time from its constant parameters; the parameters
//! that a texture drives are listed here with that texture. At a shading point
//! [`MaterialTextures::at`] looks every texture up, writes the values into a copy of the
//! lobe's base [`ParamSet`] and calls the model's own `build`: the same code path as a
//! constant parameter, so a uniform texture gives the constant's model bit for bit and no
//! model needs to know about textures. The loader has already clamped each texture to its
//! parameter's range, so the build sees only valid values; should a model still refuse a
//! combination (a cross-parameter rule), the lobe keeps its load-time model.

use super::{TexPoint, Texture};
use crate::brdf::{Built, ParamError, ParamKind, ParamSet, ParamValue};
use crate::material::{Lobe, Material};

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
    /// The material as it is at one shading point: the textured lobes rebuilt with their
    /// looked-up values, the others shared.
    pub fn at(&self, material: &Material, p: &TexPoint) -> Material {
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
        for (k, tl) in self.lobes.iter().enumerate() {
            let Some(slot) = lobes.get_mut(tl.lobe) else {
                continue;
            };
            let built = with_params(self as *const _ as usize + k, &tl.base, |params| {
                for tp in &tl.params {
                    params.set(&tp.name, tp.value(p));
                }
                (tl.build)(params)
            });
            if let Ok(built) = built {
                slot.brdf = built.brdf;
            }
        }
        Material {
            name: String::new(),
            lobes,
            subsurface: material.subsurface.clone(),
            textures: None,
            relief: material.relief.clone(),
        }
    }
}

/// Run `f` on this thread's working copy of a lobe's parameter set (made from `base` on
/// first use, then reused: only the textured values change between points, and `set`
/// overwrites them in place without allocating). A copy is reused only while its base
/// equals `base`, so a later material at the same address never sees stale parameters.
fn with_params<R>(key: usize, base: &ParamSet, f: impl FnOnce(&mut ParamSet) -> R) -> R {
    use std::cell::RefCell;
    type Slot = (usize, ParamSet, ParamSet);
    thread_local! {
        static WORKING: RefCell<Vec<Slot>> = const { RefCell::new(Vec::new()) };
    }
    WORKING.with(|w| {
        let mut w = w.borrow_mut();
        let i = match w.iter().position(|(k, b, _)| *k == key && b == base) {
            Some(i) => i,
            None => {
                if w.len() >= 64 {
                    w.clear();
                }
                w.push((key, base.clone(), base.clone()));
                w.len() - 1
            }
        };
        f(&mut w[i].2)
    })
}

impl Material {
    /// This material at a shading point: itself when it has no textures (no copy made),
    /// else the material with its textured lobes rebuilt there.
    pub fn at_point(&self, p: &TexPoint) -> std::borrow::Cow<'_, Material> {
        match &self.textures {
            None => std::borrow::Cow::Borrowed(self),
            Some(t) => std::borrow::Cow::Owned(t.at(self, p)),
        }
    }
}

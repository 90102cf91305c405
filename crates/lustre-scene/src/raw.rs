//! The scene file as written: serde structures that keep every value's byte span.
//!
//! This is the first of the loader's two stages (parse raw, then resolve). Nothing here
//! checks meaning; it only fixes the shape of the file (`deny_unknown_fields` catches typos)
//! and remembers where each value came from, so that [`crate::resolve`] can point at it.
//! Material parameters are free-form (each model has its own list), so materials are kept as
//! ordered key/value tables with spans, see [`FreeTable`].

use serde::de::{Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

pub(crate) type Vec3Raw = Spanned<[f64; 3]>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScene {
    pub camera: Option<Spanned<RawCamera>>,
    pub render: Option<Spanned<RawRender>>,
    pub background: Option<Vec3Raw>,
    pub ambient: Option<Vec3Raw>,
    #[serde(default)]
    pub material: Vec<Spanned<FreeTable>>,
    #[serde(default)]
    pub light: Vec<Spanned<RawLight>>,
    #[serde(default)]
    pub object: Vec<Spanned<RawObject>>,
    pub environment: Option<Spanned<RawEnvironment>>,
    /// Checked here for shape (unknown fields, types); read by `animation::load_str`,
    /// which parses the file a second time, so that a plain load ignores time.
    #[allow(dead_code)]
    pub animation: Option<Spanned<crate::animation::raw::RawAnimation>>,
}

/// The `[environment]` table (resolve/environment.rs; FORMAT.md).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEnvironment {
    pub name: Option<Spanned<String>>,
    pub file: Option<Spanned<String>>,
    pub radiance: Option<Vec3Raw>,
    pub scale: Option<Spanned<f64>>,
    pub rotation: Option<Spanned<f64>>,
    pub up: Option<Spanned<String>>,
    pub visible: Option<Spanned<bool>>,
    pub turbidity: Option<Spanned<f64>>,
    pub ground_albedo: Option<Spanned<f64>>,
    pub sun_elevation: Option<Spanned<f64>>,
    pub sun_azimuth: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCamera {
    pub eye: Vec3Raw,
    pub look_at: Vec3Raw,
    pub up: Option<Vec3Raw>,
    pub fov: Option<Spanned<f64>>,
    pub width: Option<Spanned<i64>>,
    pub height: Option<Spanned<i64>>,
    pub near: Option<Spanned<f64>>,
    pub far: Option<Spanned<f64>>,
    /// "perspective" (the default) or "orthographic".
    pub projection: Option<Spanned<String>>,
    /// An orthographic camera's film height in world units.
    pub view_height: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRender {
    pub renderer: Option<Spanned<String>>,
    pub shading: Option<Spanned<String>>,
    pub interpolation: Option<Spanned<String>>,
    pub cull_backfaces: Option<Spanned<bool>>,
    pub convention: Option<Spanned<String>>,
    pub color_mode: Option<Spanned<String>>,
    pub exposure: Option<Spanned<f64>>,
    pub tonemap: Option<Spanned<String>>,
    pub spp: Option<Spanned<i64>>,
    pub seed: Option<Spanned<i64>>,
    pub max_depth: Option<Spanned<i64>>,
    pub shadows: Option<Spanned<bool>>,
    pub msaa: Option<Spanned<i64>>,
    pub sample_shading: Option<Spanned<bool>>,
    pub sampler: Option<Spanned<String>>,
    pub pixel_filter: Option<Spanned<String>>,
    pub trace_schedule: Option<Spanned<String>>,
    pub sample_clamp: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLight {
    #[serde(rename = "type")]
    pub kind: Spanned<String>,
    pub name: Option<Spanned<String>>,
    /// `[r, g, b]`, a grey number or a spectrum table (resolve/spectra.rs).
    pub color: Option<Spanned<toml::Value>>,
    pub intensity: Option<Spanned<f64>>,
    pub radiance: Option<Spanned<f64>>,
    pub position: Option<Vec3Raw>,
    pub direction: Option<Vec3Raw>,
    pub look_at: Option<Vec3Raw>,
    pub cutoff: Option<Spanned<f64>>,
    pub profile: Option<Spanned<String>>,
    pub exponent: Option<Spanned<f64>>,
    pub inner_angle: Option<Spanned<f64>>,
    pub falloff: Option<Spanned<toml::Value>>,
    // Area lights.
    pub corner: Option<Vec3Raw>,
    pub edge_u: Option<Vec3Raw>,
    pub edge_v: Option<Vec3Raw>,
    pub center: Option<Vec3Raw>,
    pub normal: Option<Vec3Raw>,
    pub radius: Option<Spanned<f64>>,
    pub two_sided: Option<Spanned<bool>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawObject {
    pub name: Option<Spanned<String>>,
    pub material: Option<Spanned<String>>,
    pub shape: Spanned<String>,
    pub radius: Option<Spanned<f64>>,
    pub segments: Option<Spanned<toml::Value>>,
    pub size: Option<Spanned<toml::Value>>,
    pub height: Option<Spanned<f64>>,
    pub caps: Option<Spanned<bool>>,
    pub profile: Option<Spanned<Vec<Spanned<[f64; 2]>>>>,
    pub level: Option<Spanned<i64>>,
    pub file: Option<Spanned<String>>,
    /// OBJ material or object name -> scene material name.
    pub materials: Option<Spanned<BTreeMap<String, Spanned<String>>>>,
    pub normals: Option<Spanned<String>>,
    pub crease_angle: Option<Spanned<f64>>,
    #[serde(default)]
    pub transform: Vec<Spanned<RawStep>>,
    /// `[r, g, b]`, a grey number or a spectrum table, as a light's `color`.
    pub emission: Option<Spanned<toml::Value>>,
    pub two_sided: Option<Spanned<bool>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawStep {
    pub translate: Option<Vec3Raw>,
    pub rotate: Option<Spanned<RawRotate>>,
    pub scale: Option<Spanned<toml::Value>>,
    pub matrix: Option<Spanned<toml::Value>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRotate {
    pub axis: Vec3Raw,
    pub angle: Spanned<f64>,
}

/// A material's `subsurface = { ... }` table: Jensen et al.'s dipole beneath the surface
/// (see `FORMAT.md` and docs/subsurface.md). Fixed fields, so typos are caught here.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSubsurface {
    pub preset: Option<Spanned<String>>,
    pub sigma_s_prime: Option<Vec3Raw>,
    pub sigma_a: Option<Vec3Raw>,
    pub eta: Option<Spanned<f64>>,
    pub mm_per_unit: Option<Spanned<f64>>,
    pub unit: Option<Spanned<String>>,
    pub points: Option<Spanned<i64>>,
    pub max_solid_angle: Option<Spanned<f64>>,
    pub single_scattering: Option<Spanned<bool>>,
}

/// The `lobes` list of a material: tables of the same free-form kind.
pub(crate) type SpannedLobes = Spanned<Vec<Spanned<FreeTable>>>;

/// A table whose keys are not known in advance (a material: `name`, `model`, then the
/// model's own parameters), kept in file order with the span of every key and value.
/// The key `lobes` holds nested tables of the same kind.
#[derive(Debug, Default)]
pub(crate) struct FreeTable {
    pub entries: Vec<(Spanned<String>, Spanned<toml::Value>)>,
    pub lobes: Option<(Spanned<String>, SpannedLobes)>,
    /// The key `subsurface` (materials only).
    pub subsurface: Option<(Spanned<String>, Spanned<RawSubsurface>)>,
}

impl<'de> Deserialize<'de> for FreeTable {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TableVisitor;
        impl<'de> Visitor<'de> for TableVisitor {
            type Value = FreeTable;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a table of fields")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<FreeTable, A::Error> {
                let mut table = FreeTable::default();
                while let Some(key) = map.next_key::<Spanned<String>>()? {
                    if key.get_ref() == "lobes" {
                        let lobes = map.next_value::<SpannedLobes>()?;
                        table.lobes = Some((key, lobes));
                    } else if key.get_ref() == "subsurface" {
                        let value = map.next_value::<Spanned<SubsurfaceKey>>()?;
                        let span = value.span();
                        match value.into_inner() {
                            SubsurfaceKey::Medium(sss) => {
                                table.subsurface = Some((key, Spanned::new(span, *sss)));
                            }
                            SubsurfaceKey::Parameter(v) => {
                                table.entries.push((key, Spanned::new(span, v)));
                            }
                        }
                    } else {
                        let value = map.next_value::<Spanned<toml::Value>>()?;
                        table.entries.push((key, value));
                    }
                }
                Ok(table)
            }
        }
        deserializer.deserialize_map(TableVisitor)
    }
}

/// What the key `subsurface` holds: a table is the material's medium beneath its surface
/// ([`RawSubsurface`]); any other value is the model parameter of that name (the principled
/// model's `subsurface` blend, a number), kept with the other parameters.
enum SubsurfaceKey {
    Medium(Box<RawSubsurface>),
    Parameter(toml::Value),
}

impl<'de> Deserialize<'de> for SubsurfaceKey {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
        use serde::de::SeqAccess;
        struct KeyVisitor;
        impl<'de> Visitor<'de> for KeyVisitor {
            type Value = SubsurfaceKey;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a table { preset | sigma_s_prime + sigma_a, ... } or a number")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<SubsurfaceKey, A::Error> {
                RawSubsurface::deserialize(MapAccessDeserializer::new(map))
                    .map(|sss| SubsurfaceKey::Medium(Box::new(sss)))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<SubsurfaceKey, A::Error> {
                toml::Value::deserialize(SeqAccessDeserializer::new(seq))
                    .map(SubsurfaceKey::Parameter)
            }
            fn visit_f64<E>(self, v: f64) -> Result<SubsurfaceKey, E> {
                Ok(SubsurfaceKey::Parameter(toml::Value::Float(v)))
            }
            fn visit_i64<E>(self, v: i64) -> Result<SubsurfaceKey, E> {
                Ok(SubsurfaceKey::Parameter(toml::Value::Integer(v)))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<SubsurfaceKey, E> {
                i64::try_from(v)
                    .map(|v| SubsurfaceKey::Parameter(toml::Value::Integer(v)))
                    .map_err(|_| E::custom("integer out of range"))
            }
            fn visit_bool<E>(self, v: bool) -> Result<SubsurfaceKey, E> {
                Ok(SubsurfaceKey::Parameter(toml::Value::Boolean(v)))
            }
            fn visit_str<E>(self, v: &str) -> Result<SubsurfaceKey, E> {
                Ok(SubsurfaceKey::Parameter(toml::Value::String(v.to_string())))
            }
        }
        deserializer.deserialize_any(KeyVisitor)
    }
}

impl FreeTable {
    pub fn get(&self, key: &str) -> Option<&(Spanned<String>, Spanned<toml::Value>)> {
        self.entries.iter().find(|(k, _)| k.get_ref() == key)
    }
}

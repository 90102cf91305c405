//! The unknowns of a fit: which parameters are free, their boxes and scales, and the map
//! between normalised coordinates t in [0, 1] and parameter values.

use super::*;

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Scale {
    Linear,
    /// v = lo (hi / lo)^t, lo > 0.
    Log,
    /// v = lo + (1 + hi - lo)^t - 1.
    Log1p,
}

#[derive(Clone, Debug)]
pub(super) struct Var {
    pub(super) name: &'static str,
    /// None for a Float or a grey colour; the channel for per-channel colours.
    pub(super) channel: Option<usize>,
    pub(super) is_color: bool,
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) scale: Scale,
}

impl Var {
    pub(super) fn value(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        let v = match self.scale {
            Scale::Linear => self.lo + t * (self.hi - self.lo),
            Scale::Log => self.lo * (self.hi / self.lo).powf(t),
            Scale::Log1p => self.lo + (1.0 + self.hi - self.lo).powf(t) - 1.0,
        };
        v.clamp(self.lo, self.hi)
    }
    pub(super) fn t(&self, v: f64) -> f64 {
        let v = v.clamp(self.lo, self.hi);
        let t = match self.scale {
            Scale::Linear => {
                if self.hi > self.lo {
                    (v - self.lo) / (self.hi - self.lo)
                } else {
                    0.0
                }
            }
            Scale::Log => (v / self.lo).ln() / (self.hi / self.lo).ln(),
            Scale::Log1p => (1.0 + v - self.lo).ln() / (1.0 + self.hi - self.lo).ln(),
        };
        t.clamp(0.0, 1.0)
    }
}

pub(super) fn make_vars(info: &ModelInfo, opts: &FitOptions) -> Result<Vec<Var>> {
    if let Some(free) = &opts.free {
        for n in free {
            if info.param(n).is_none() {
                return Err(AnalysisError::Invalid(format!(
                    "{}: cannot fit unknown parameter '{n}'",
                    info.key
                )));
            }
        }
    }
    let mut vars = Vec::new();
    for p in info.params {
        let chosen = match &opts.free {
            Some(free) => free.iter().any(|n| n == p.name),
            // A parameter the held choices make inactive (`ior` when `fresnel` is not
            // "dielectric") is no unknown.
            None => {
                opts.fixed.get(p.name).is_none()
                    && !is_zero_switch(p)
                    && p.is_active(info, &opts.fixed)
            }
        };
        if !chosen {
            continue;
        }
        let (min, max, is_color) = match p.kind {
            ParamKind::Float { min, max } => (min, max, false),
            ParamKind::Color { min, max } => (min, max, true),
            _ => continue,
        };
        let (mut lo, mut hi) = (min, max);
        if let Some((_, a, b)) = opts.bounds.iter().find(|(n, _, _)| n == p.name) {
            lo = a.max(min);
            hi = b.min(max);
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(AnalysisError::Invalid(format!(
                    "{}: bounds for '{}' [{a}, {b}] do not meet its range [{min}, {max}]",
                    info.key, p.name
                )));
            }
        }
        let scale = if lo > 0.0 && hi / lo > 50.0 {
            Scale::Log
        } else if lo >= 0.0 && hi - lo > 50.0 {
            Scale::Log1p
        } else {
            Scale::Linear
        };
        let channels: Vec<Option<usize>> = if is_color && opts.color_fit == ColorFit::PerChannel {
            vec![Some(0), Some(1), Some(2)]
        } else {
            vec![None]
        };
        for channel in channels {
            vars.push(Var {
                name: p.name,
                channel,
                is_color,
                lo,
                hi,
                scale,
            });
        }
    }
    Ok(vars)
}

pub(super) fn default_value(d: ParamDefault) -> ParamValue {
    match d {
        ParamDefault::Float(v) => ParamValue::Float(v),
        ParamDefault::Color(c) => ParamValue::Color(c),
        ParamDefault::Bool(b) => ParamValue::Bool(b),
        ParamDefault::Text(t) => ParamValue::Text(t.to_string()),
    }
}

/// A parameter whose zero means "use another parameter" (its default is 0, the bottom of its
/// range, and its doc says "0 = ..." or "0 means"): fitting it would jump across that switch.
pub(super) fn is_zero_switch(p: &lustre_core::brdf::ParamInfo) -> bool {
    matches!(
        (p.kind, p.default),
        (ParamKind::Float { min, .. }, ParamDefault::Float(d)) if min == 0.0 && d == 0.0
    ) && (p.doc.contains("0 = ") || p.doc.contains("0 means"))
}

/// The fixed parameters that this model has (others are dropped).
pub(super) fn fixed_for(info: &ModelInfo, fixed: &ParamSet) -> ParamSet {
    ParamSet {
        values: fixed
            .values
            .iter()
            .filter(|(n, _)| info.param(n).is_some())
            .cloned()
            .collect(),
    }
}

pub(super) fn params_at(info: &ModelInfo, vars: &[Var], t: &[f64], fixed: &ParamSet) -> ParamSet {
    let mut set = fixed.clone();
    for (var, &ti) in vars.iter().zip(t) {
        let v = var.value(ti);
        if !var.is_color {
            set.set(var.name, ParamValue::Float(v));
            continue;
        }
        match var.channel {
            None => set.set(var.name, ParamValue::Color([v; 3])),
            Some(c) => {
                let mut col = match set.get(var.name) {
                    Some(ParamValue::Color(col)) => *col,
                    Some(ParamValue::Float(g)) => [*g; 3],
                    _ => match info.param(var.name).map(|p| p.default) {
                        Some(ParamDefault::Color(col)) => col,
                        _ => [v; 3],
                    },
                };
                col[c] = v;
                set.set(var.name, ParamValue::Color(col));
            }
        }
    }
    set
}

pub(super) fn default_t(info: &ModelInfo, vars: &[Var], fixed: &ParamSet) -> Vec<f64> {
    vars.iter()
        .map(|var| {
            let v = match (fixed.get(var.name), info.param(var.name).map(|p| p.default)) {
                (Some(ParamValue::Float(x)), _) => *x,
                (Some(ParamValue::Color(c)), _) => c[var.channel.unwrap_or(0)],
                (_, Some(ParamDefault::Float(x))) => x,
                (_, Some(ParamDefault::Color(c))) => match var.channel {
                    Some(ch) => c[ch],
                    None => (c[0] + c[1] + c[2]) / 3.0,
                },
                _ => var.lo,
            };
            var.t(v)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    pub(super) fn scales_invert() {
        for (lo, hi, s) in [
            (0.0, 1.0, Scale::Linear),
            (0.001, 1.0, Scale::Log),
            (0.0, 10000.0, Scale::Log1p),
        ] {
            let v = Var {
                name: "x",
                channel: None,
                is_color: false,
                lo,
                hi,
                scale: s,
            };
            for t in [0.0, 0.2, 0.7, 1.0] {
                assert!((v.t(v.value(t)) - t).abs() < 1e-9);
            }
        }
    }
}

//! The `lustre fit` and `lustre compare` commands: where the data comes from, and what each
//! command writes.

use super::*;

/// Where fitting data comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum DataSource {
    /// The laboratory CSV (see [`crate::measured`]).
    Csv(PathBuf),
    /// A MERL binary file, thinned for fitting.
    Merl { path: PathBuf, subsample: Subsample },
}

impl DataSource {
    /// `.binary` files are MERL (default subsampling), anything else CSV.
    pub fn from_path(path: impl Into<PathBuf>) -> DataSource {
        let path = path.into();
        if path.extension().is_some_and(|e| e == "binary") {
            DataSource::Merl {
                path,
                subsample: Subsample::default(),
            }
        } else {
            DataSource::Csv(path)
        }
    }
}

/// Data ready for fitting, with what the data-vs-fit plot draws as "data".
#[derive(Clone, Debug)]
pub struct LoadedData {
    pub measurements: Measurements,
    pub label: String,
    /// For a MERL table, the interpolated table itself: the plot samples it in the plane of
    /// incidence. For a CSV, the plot uses the samples that lie in the plane.
    pub reference: Option<Subject>,
}

/// Read a data source.
pub fn load(source: &DataSource) -> Result<LoadedData> {
    match source {
        DataSource::Csv(p) => Ok(LoadedData {
            measurements: Measurements::read_csv(p)?,
            label: file_label(p),
            reference: None,
        }),
        DataSource::Merl { path, subsample } => {
            let m = MeasuredBrdf::read_merl(path)?;
            Ok(LoadedData {
                measurements: m.to_measurements(*subsample),
                label: file_label(path),
                reference: Some(Subject::new(file_label(path), Arc::new(m))),
            })
        }
    }
}

fn file_label(p: &std::path::Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "data".into())
}

/// What `lustre fit` does.
#[derive(Clone, Debug)]
pub struct FitCommand {
    pub data: DataSource,
    pub options: FitOptions,
    /// Data against fit in the plane of incidence (PNG or SVG by extension).
    pub plot: Option<PathBuf>,
    /// The text report.
    pub report: Option<PathBuf>,
}

/// Load the data, fit, write the optional plot and report, return the report.
pub fn run(cmd: &FitCommand) -> Result<FitReport> {
    let data = load(&cmd.data)?;
    let report = fit(&data.measurements, &cmd.options)?;
    if let Some(path) = &cmd.plot {
        let title = format!("{} fitted to {}", report.model, data.label);
        plot::data_vs_fit(path, &title, &data, &[report.spec().build()?])?;
    }
    if let Some(path) = &cmd.report {
        crate::measured::write_lab_file(path, report.to_text().as_bytes())?;
    }
    Ok(report)
}

/// What `lustre compare` does.
#[derive(Clone, Debug)]
pub struct CompareCommand {
    pub data: DataSource,
    pub models: Vec<String>,
    /// Options shared by every fit (its `model` is ignored).
    pub options: FitOptions,
    pub plot: Option<PathBuf>,
    /// The Markdown table and the per-model reports.
    pub report: Option<PathBuf>,
}

/// The outcome of `lustre compare`.
#[derive(Debug)]
pub struct CompareReport {
    /// Best first.
    pub reports: Vec<FitReport>,
    pub failed: Vec<(String, AnalysisError)>,
    pub table: String,
}

/// Fit every model, write the overlay plot and the table, return them best first.
pub fn run_compare(cmd: &CompareCommand) -> Result<CompareReport> {
    let data = load(&cmd.data)?;
    let (reports, failed) = compare(&data.measurements, &cmd.models, &cmd.options);
    if reports.is_empty() {
        let why: Vec<String> = failed.iter().map(|(m, e)| format!("{m}: {e}")).collect();
        return Err(AnalysisError::Invalid(format!(
            "no model could be fitted: {}",
            why.join("; ")
        )));
    }
    let table = comparison_table(&reports);
    if let Some(path) = &cmd.plot {
        let subjects: Vec<Subject> = reports
            .iter()
            .map(|r| r.spec().build())
            .collect::<Result<_>>()?;
        plot::data_vs_fit(
            path,
            &format!("Models fitted to {}", data.label),
            &data,
            &subjects,
        )?;
    }
    if let Some(path) = &cmd.report {
        let mut s = table.clone();
        for r in &reports {
            s.push('\n');
            s.push_str(&r.to_text());
        }
        for (m, e) in &failed {
            s.push_str(&format!("\n{m}: not fitted: {e}\n"));
        }
        crate::measured::write_lab_file(path, s.as_bytes())?;
    }
    Ok(CompareReport {
        reports,
        failed,
        table,
    })
}

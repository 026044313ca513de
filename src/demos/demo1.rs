//! Demo 1, the tutorial's linear airframe: LL and LD with their derivative tables LO
//! and LA (all four Mach rows of appendix C), two 1 - cosine gusts and the units
//! component, at appendix C case 3 (Mach 0.8, 12,192 m).

use std::path::{Path, PathBuf};

use crate::components::{
    Gust, LateralDerivatives, LinearLateral, LinearLongitudinal, LongitudinalDerivatives, Units,
};
use crate::runtime::io::{read_ax, read_matrix_file};
use crate::runtime::linear::LinearModel;
use crate::runtime::output::{svg_to_png, OutputError};
use crate::runtime::solve::rk4_step_limit;
use crate::runtime::{Method, Model, Part};

use super::DemoError;

crate::model! {
    /// The tutorial model (EASY5 `ae_demo1`).
    pub struct Demo1 {
        un: Units,
        lo: LongitudinalDerivatives,
        la: LateralDerivatives,
        ll: LinearLongitudinal,
        ld: LinearLateral,
        gu: Gust,
        gu11: Gust,
    }
    connect {
        lo => ll;
        la => ld;
        gu => ll;
        gu11 => ld;
    }
}

/// Linear-model inputs, in the guide's order.
pub const INPUTS: [&str; 4] = ["ll.de", "ll.dp", "ld.da", "ld.dr"];

/// Linear-model outputs (the states), in the guide's order.
pub const OUTPUTS: [&str; 8] = [
    "ll.du", "ll.w", "ll.q", "ll.dt", "ld.v", "ld.p", "ld.r", "ld.phi",
];

/// The tutorial's six displays: (title, unit label, signals).
pub const DISPLAYS: [(&str, &str, &[&str]); 6] = [
    (
        "Display 1: gust profiles WM2GU(3), WM2GU11(2)",
        "m/s",
        &["gu.wm(3)", "gu11.wm(2)"],
    ),
    (
        "Display 2: Q LL, DT LL, NZ LL",
        "rad/s, rad, -",
        &["ll.q", "ll.dt", "ll.nz"],
    ),
    ("Display 3: DU LL, W LL", "m/s", &["ll.du", "ll.w"]),
    ("Display 4: R LD, PHI LD", "rad/s, rad", &["ld.r", "ld.phi"]),
    (
        "Display 5: V LD, P LD, PD LD",
        "m/s, rad/s, rad/s^2",
        &["ld.v", "ld.p", "ld.pd"],
    ),
    ("Display 6: BET LD, ALP LL", "rad", &["ld.bet", "ll.alp"]),
];

/// Build demo 1 from the shipped files in `data`: the derivative tables from the
/// tutorial's matrix-editor files, the flight condition from `si3.ax`, the gusts of
/// Table 2-4 from `demo1_gusts.ax`.
pub fn build(data: &Path) -> Result<Model<Demo1>, DemoError> {
    let mut model = Demo1::default().build()?;
    configure(&mut model, data)?;
    Ok(model)
}

/// Give any model holding demo 1's instances (`lo`, `la`, `ll`, `ld`, `gu`, `gu11`,
/// under those names) demo 1's data, as [`build`] does: a model that adds to demo 1
/// (a controller, a sensor) starts from the tutorial's airframe this way.
pub fn configure<C: Part>(model: &mut Model<C>, data: &Path) -> Result<(), DemoError> {
    let lo = read_matrix_file(&data.join("ae_derivatives_lo.V4x18"))?;
    model.set_parameter_from_matrix("lo", "cof", &lo)?;
    let la = read_matrix_file(&data.join("ae_derivatives_la.V4x16"))?;
    model.set_parameter_from_matrix("la", "cof", &la)?;
    model.apply_aux(&read_ax(&data.join("si3.ax"))?)?;
    model.apply_aux(&read_ax(&data.join("demo1_gusts.ax"))?)?;
    Ok(())
}

/// Why a run of the demo 1 example was refused or failed, naming the option or the path
/// at fault. The options and the output folders are checked before anything is
/// simulated; only writing the files and moving them into place come after the run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("--step {step} is for --method rk4: {method} chooses its own steps")]
    StepWithoutRk4 { method: &'static str, step: f64 },
    #[error("--step {step} is not a step: it must be a positive number of seconds")]
    BadStep { step: f64 },
    #[error("--{option} {value:e} is for --method gear or dopri: rk4 takes fixed steps (--step)")]
    ToleranceWithRk4 { option: &'static str, value: f64 },
    #[error(
        "RK4 step {step} s is beyond the stability limit {limit:.6} s of the linear model at \
         t = 0, set by mode {mode} of the eigenvalue table (eigenvalue {}): the states would \
         be garbage; use --step {} or less, or --force to run anyway",
        eigenvalue_text(*.re, *.im),
        rounded_down(*.limit)
    )]
    UnstableStep {
        step: f64,
        limit: f64,
        /// The mode's number in the eigenvalue table (0 if not found there).
        mode: usize,
        /// Its eigenvalue, real and imaginary parts (1/s).
        re: f64,
        im: f64,
    },
    #[error("cannot create output folder {}: {source}", .path.display())]
    CreateFolder {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write into folder {}: {source}", .path.display())]
    NotWritable {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write {}: it is a folder", .path.display())]
    IsFolder { path: PathBuf },
    #[error("cannot write {}: {source}", .path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: OutputError,
    },
    #[error("cannot move {} into place as {}: {source}", .from.display(), .to.display())]
    Rename {
        from: PathBuf,
        to: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

fn eigenvalue_text(re: f64, im: f64) -> String {
    if im == 0.0 {
        format!("{re:.6}")
    } else {
        format!("{re:.6} ± {:.6}i", im.abs())
    }
}

/// `x > 0` rounded down to three significant digits: a step to suggest that is inside
/// the limit.
fn rounded_down(x: f64) -> String {
    let exponent = x.log10().floor().clamp(-300.0, 300.0) as i32;
    let digits = (2 - exponent).clamp(0, 300);
    let scale = 10f64.powi(digits);
    format!("{:.*}", digits as usize, (x * scale).floor() / scale)
}

/// Width of the PNG copies of the plots, px.
pub const PNG_WIDTH: u32 = 1600;

/// The default step of `--method rk4`, in seconds.
pub const RK4_STEP: f64 = 0.01;

/// The integrator of a run: `method` with its step or tolerances as given on the
/// command line (`None` where not given). A step is only for RK4, tolerances only for
/// the variable-step methods: an option the method would ignore is refused.
pub fn method(
    method: Method,
    step: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> Result<Method, RunError> {
    match (method, step) {
        (Method::Rk4 { .. }, step) => {
            for (option, value) in [("rtol", rtol), ("atol", atol)] {
                if let Some(value) = value {
                    return Err(RunError::ToleranceWithRk4 { option, value });
                }
            }
            let step = step.unwrap_or(RK4_STEP);
            if !(step > 0.0 && step.is_finite()) {
                return Err(RunError::BadStep { step });
            }
            Ok(Method::Rk4 { step })
        }
        (other, Some(step)) => Err(RunError::StepWithoutRk4 {
            method: if other == Method::Gear {
                "gear"
            } else {
                "dopri"
            },
            step,
        }),
        (other, None) => Ok(other),
    }
}

/// Refuses an RK4 step beyond the stability limit of `linear` (the model linearised at
/// the start): `|R(h lambda)| <= 1` for every eigenvalue, see [`rk4_step_limit`].
/// Other methods, and models with no mode that limits the step, pass.
pub fn check_rk4_step(linear: &LinearModel, method: Method) -> Result<(), RunError> {
    let Method::Rk4 { step } = method else {
        return Ok(());
    };
    let eigenvalues = linear.eigenvalues();
    let Some(limit) = rk4_step_limit(&eigenvalues) else {
        return Ok(());
    };
    if step <= limit.max_step {
        return Ok(());
    }
    let (re, im) = (limit.eigenvalue.re, limit.eigenvalue.im);
    let mode = linear
        .modes()
        .iter()
        .position(|m| m.real == re && m.imag == im.abs())
        .map_or(0, |k| k + 1);
    Err(RunError::UnstableStep {
        step,
        limit: limit.max_step,
        mode,
        re,
        im,
    })
}

/// The files of a run: the CSV and the plot in the output folder, and the JSON report
/// if asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputPaths {
    pub csv: PathBuf,
    pub plot: PathBuf,
    pub json: Option<PathBuf>,
}

/// Creates the output folder and the JSON file's folder and checks that the three
/// files can be written there, before anything is simulated.
pub fn prepare_outputs(out: &Path, json: Option<&Path>) -> Result<OutputPaths, RunError> {
    let paths = OutputPaths {
        csv: out.join("demo1.csv"),
        plot: out.join("demo1_displays.svg"),
        json: json.map(Path::to_path_buf),
    };
    prepare_folders(out, json, &["demo1.csv", "demo1_displays.svg"])?;
    Ok(paths)
}

/// Creates the output folder `out` and the folder of the `json` file, checks that
/// both can be written and that none of the `files` (in `out`) nor `json` is a
/// folder: what every demo checks before it simulates anything.
pub fn prepare_folders(out: &Path, json: Option<&Path>, files: &[&str]) -> Result<(), RunError> {
    let mut folders = vec![out.to_path_buf()];
    if let Some(json) = json {
        let parent = json.parent().filter(|p| !p.as_os_str().is_empty());
        folders.push(parent.unwrap_or(Path::new(".")).to_path_buf());
    }
    for folder in &folders {
        std::fs::create_dir_all(folder).map_err(|source| RunError::CreateFolder {
            path: folder.clone(),
            source,
        })?;
        let probe = staged(&folder.join("demo-write-check"));
        std::fs::File::create(&probe).map_err(|source| RunError::NotWritable {
            path: folder.clone(),
            source,
        })?;
        // Best effort: the probe is empty and hidden; a leftover harms nothing.
        let _ = std::fs::remove_file(&probe);
    }
    let paths = files
        .iter()
        .map(|f| out.join(f))
        .chain(json.map(Path::to_path_buf));
    for path in paths {
        if path.is_dir() {
            return Err(RunError::IsFolder { path });
        }
    }
    Ok(())
}

/// Files written beside their destinations and moved into place together by
/// [`commit`](Self::commit): a file that cannot be written replaces none of the old
/// outputs and leaves none of the new ones behind (dropped uncommitted, the staged
/// files are removed).
#[derive(Debug, Default)]
pub struct StagedFiles {
    /// (staged file, destination)
    files: Vec<(PathBuf, PathBuf)>,
}

impl StagedFiles {
    /// Writes `path`'s contents, by `write`, to a hidden sibling of `path`.
    pub fn write(
        &mut self,
        path: &Path,
        write: impl FnOnce(&Path) -> Result<(), OutputError>,
    ) -> Result<(), RunError> {
        let temporary = staged(path);
        self.files.push((temporary.clone(), path.to_path_buf()));
        write(&temporary).map_err(|source| RunError::Write {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Writes a plot, by `draw`, as SVG to `svg`, and its PNG copy beside it (the
    /// same name with `.png`, 1600 px wide, for pasting into a report); a machine
    /// without fonts gets a PNG without text and a warning on stderr.
    pub fn write_plot(
        &mut self,
        svg: &Path,
        draw: impl FnOnce(&Path) -> Result<(), OutputError>,
    ) -> Result<(), RunError> {
        self.write(svg, draw)?;
        let drawn = staged(svg);
        self.write(&svg.with_extension("png"), |to| {
            let report = svg_to_png(&drawn, to, PNG_WIDTH)?;
            if let Some(warning) = report.warning {
                eprintln!("warning: {warning}");
            }
            Ok(())
        })
    }

    /// Moves every staged file into place.
    pub fn commit(mut self) -> Result<(), RunError> {
        for (temporary, path) in &self.files {
            std::fs::rename(temporary, path).map_err(|source| RunError::Rename {
                from: temporary.clone(),
                to: path.clone(),
                source,
            })?;
        }
        self.files.clear();
        Ok(())
    }
}

impl Drop for StagedFiles {
    fn drop(&mut self) {
        for (temporary, _) in &self.files {
            // Best effort: a file already moved, or never created, is not there.
            let _ = std::fs::remove_file(temporary);
        }
    }
}

/// The hidden sibling `path` is first written to: `.name.partial` in its folder.
fn staged(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.partial"))
}

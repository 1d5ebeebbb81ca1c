//! TurbulentWind FMU: hub-height longitudinal wind speed `v` [m/s] and its
//! derivative `dv_dt` [m/s^2], either synthesised with the IEC 61400-1 Ed. 3
//! Normal Turbulence Model (Kaimal spectrum) or played back from a wind file.
//!
//! * [`kaimal`]: NTM parameters, Kaimal spectrum and the seeded synthesis;
//! * [`record`]: the wind record and its C1 cubic Hermite playback;
//! * [`wind_file`]: OpenFAST InflowWind uniform and CSV wind-file loading.
//!
//! This file maps them onto the FMU's variables (generated from
//! `modelDescription/TurbulentWind.xml`, which also holds the parameters'
//! ranges the export layer enforces): the record is built once at
//! initialization, and every step only evaluates it at the new time.

#![forbid(unsafe_code)]

pub mod kaimal;
pub mod record;
pub mod wind_file;

use fmu_export::{Environment, FileBacked, FileStamp, Model, Outcome, Report};
use kaimal::NtmParams;
use record::{Continuation, WindRecord};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fmu_export::variables!();

/// A wind file's record and the path it was read from.
#[derive(Debug)]
struct Played {
    record: WindRecord,
    path: PathBuf,
}

/// Where the record in use comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Source {
    /// Synthesised from the NTM parameters.
    #[default]
    Synthesis,
    /// Played back from `wind_file`.
    File,
}

/// What an FMU state keeps of the model: the coverage warning was given, and
/// the stamp of the wind file played back (none for a synthesis, which is
/// deterministic from the parameters).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub warned_coverage: bool,
    pub wind_file: FileStamp,
}

fmu_export::model_state!(State {
    warned_coverage,
    wind_file
});

#[derive(Clone, Debug, Default)]
pub struct TurbulentWind {
    source: Source,
    /// The synthesised record with the parameters it was synthesised from,
    /// shared between clones (FMU states); kept while a file plays, so that
    /// going back to the same parameters does not synthesise again.
    synthesis: Option<(NtmParams, Arc<WindRecord>)>,
    /// The wind file played back, when `wind_file` names one.
    file: FileBacked<Played>,
    /// The record was built at the last `prepare` (for the event at `start`).
    fresh: bool,
    /// The warning on the run outliving the record has been given.
    warned_coverage: bool,
}

/// The synthesis the parameters define.
fn ntm_params(v: &Vars) -> NtmParams {
    NtmParams {
        v_hub: v.V_hub,
        z_hub: v.z_hub,
        i_ref: v.I_ref,
        seed: v.seed as u64,
        t_record: v.T_record,
        dt: v.dt_synthesis,
        rotor_diameter: v.rotor_diameter,
    }
}

fn synthesize(p: &NtmParams) -> Result<WindRecord, String> {
    p.validate().map_err(|e| {
        format!(
            "T_record = {} s with dt_synthesis = {} s: {e}",
            p.t_record, p.dt
        )
    })?;
    kaimal::synthesize(p).map_err(|e| {
        format!(
            "NTM synthesis of T_record = {} s at dt_synthesis = {} s failed: {e}",
            p.t_record, p.dt
        )
    })
}

fn load_file(text: &str, path: &Path) -> Result<Played, String> {
    let record =
        wind_file::parse_wind_file(text, path).map_err(|e| format!("wind_file refused: {e}"))?;
    Ok(Played {
        record,
        path: path.to_path_buf(),
    })
}

impl TurbulentWind {
    /// The record in use (none before a successful `prepare`).
    fn record(&self) -> Option<&WindRecord> {
        match self.source {
            Source::Synthesis => self.synthesis.as_ref().map(|(_, r)| &**r),
            Source::File => self.file.get().map(|f| &f.record),
        }
    }

    /// Warns (once) when the run reaches beyond what the record covers.
    fn check_coverage(&mut self, v: &Vars, env: &Environment, report: &mut dyn Report) {
        let Some(r) = self.record() else { return };
        let (first, last) = (r.start_time(), r.start_time() + r.duration());
        let start = env.start_time;
        let stop = env.stop_time.unwrap_or(start);
        let slack = 1e-9 * last.abs().max(1.0);
        if start >= first - slack && stop <= last + slack {
            return;
        }
        let played = match self.source {
            Source::Synthesis => None,
            Source::File => self.file.get(),
        };
        match (played, r.continuation()) {
            (None, _) | (_, Continuation::Periodic) => report.warning(&format!(
                "the run [{start}, {stop}] s is longer than the synthesised record [{first}, {last}] s \
                 (T_record = {} s): the wind repeats periodically; raise T_record for an \
                 aperiodic series",
                v.T_record
            )),
            (Some(f), Continuation::Held) => report.warning(&format!(
                "the run [{start}, {stop}] s reaches beyond the samples of {} [{first}, {last}] s: \
                 the first / last wind speed is held there with dv_dt = 0",
                fmu_export::shown_path(&f.path)
            )),
        }
        self.warned_coverage = true;
    }
}

/// Sets the outputs to the record at `t`: allocation-free.
fn write_outputs(v: &mut Vars, r: &WindRecord, t: f64) {
    let (speed, slope) = r.eval(t);
    v.v = speed;
    v.dv_dt = slope;
}

impl Model for TurbulentWind {
    type Vars = Vars;
    type State = State;

    /// Builds the record: synthesised again only when the NTM parameters
    /// changed, a wind file read again only when `wind_file` (or what it
    /// resolves to) changed.
    fn prepare(&mut self, v: &Vars, env: &Environment) -> Outcome {
        let file = v.wind_file.trim();
        self.fresh = false;
        if file.is_empty() {
            self.source = Source::Synthesis;
            self.file.clear();
            let p = ntm_params(v);
            if self.synthesis.as_ref().map(|(q, _)| q) != Some(&p) {
                self.synthesis = None;
                let record = synthesize(&p)?;
                self.synthesis = Some((p, Arc::new(record)));
                self.fresh = true;
            }
        } else {
            self.source = Source::File;
            let before = self.file.shared().map(Arc::as_ptr);
            self.file.load(
                "wind_file",
                file,
                env,
                |e, path| format!("wind_file refused: {}", wind_file::read_error(e, path)),
                load_file,
            )?;
            self.fresh = self.file.shared().map(Arc::as_ptr) != before;
        }
        Ok(())
    }

    fn start(&mut self, v: &mut Vars, env: &Environment, report: &mut dyn Report) -> Outcome {
        let r = self.record().ok_or("the model is not initialized")?;
        if self.fresh && report.events_enabled() {
            let (mean, std) = r.mean_and_std();
            let what = match self.source {
                Source::Synthesis => format!("IEC 61400-1 NTM record, seed {}", v.seed),
                Source::File => format!(
                    "wind file {}",
                    self.file
                        .get()
                        .map_or_else(String::new, |f| fmu_export::shown_path(&f.path))
                ),
            };
            report.event(&format!(
                "{what}: {} nodes over [{}, {}] s, mean {mean:.6} m/s, standard deviation {std:.6} m/s",
                r.len(),
                r.start_time(),
                r.start_time() + r.duration()
            ));
        }
        self.fresh = false;
        v.sigma_1 = kaimal::sigma_1(v.V_hub, v.I_ref);
        v.L_1 = kaimal::kaimal_length(v.z_hub);
        if !self.warned_coverage {
            self.check_coverage(v, env, report);
        }
        if let Some(r) = self.record() {
            write_outputs(v, r, env.start_time);
        }
        Ok(())
    }

    /// The outputs depend on the time only: they are up to date after every step.
    fn update_outputs(&mut self, _: &mut Vars, _: &mut dyn Report) {}

    fn do_step(&mut self, v: &mut Vars, t: f64, h: f64, _: &mut dyn Report) -> Outcome {
        let r = self.record().ok_or("the model is not initialized")?;
        write_outputs(v, r, t + h);
        Ok(())
    }

    fn state(&self) -> State {
        State {
            warned_coverage: self.warned_coverage,
            wind_file: self.file.stamp(),
        }
    }

    /// After `prepare` from the restored variables (which synthesised the
    /// record again, or read the wind file again as at initialization): the
    /// wind file must be the one the state was saved with.
    fn set_state(&mut self, _: &Vars, s: State) -> Outcome {
        self.file.check("wind_file", s.wind_file)?;
        self.warned_coverage = s.warned_coverage;
        Ok(())
    }
}

fmu_export::export_fmi2!(TurbulentWind);

#[cfg(test)]
mod tests;

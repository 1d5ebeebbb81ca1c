//! TurbulentWind FMU: hub-height longitudinal wind speed `v` [m/s] and its
//! derivative `dv_dt` [m/s^2], either synthesised with the IEC 61400-1 Ed. 3
//! Normal Turbulence Model (Kaimal spectrum) or played back from a wind file.
//!
//! * [`kaimal`]: NTM parameters, Kaimal spectrum and the seeded synthesis;
//! * [`record`]: the wind record and its C1 cubic Hermite playback;
//! * [`wind_file`]: OpenFAST InflowWind uniform and CSV wind-file loading.
//!
//! This file maps them onto the FMU's variables (generated from
//! `modelDescription/TurbulentWind.xml`): the record is built once at
//! initialization, and every step only evaluates it at the new time.

#![forbid(unsafe_code)]

pub mod kaimal;
pub mod record;
pub mod wind_file;

use fmu_export::{Environment, Model, Report, StateError, StateReader, StateWriter};
use kaimal::NtmParams;
use record::{Continuation, WindRecord};
use std::path::PathBuf;
use std::sync::Arc;

mod variables {
    include!(concat!(env!("OUT_DIR"), "/variables.rs"));
}
pub use variables::{vr, Vars};

/// Where the wind record comes from; two equal sources give the same record.
#[derive(Clone, Debug, PartialEq)]
enum Source {
    /// Synthesised from the NTM parameters.
    Synthesis(NtmParams),
    /// Played back from a file: `param` is the `wind_file` value as given,
    /// `path` what it resolved to (against the resources folder if relative).
    File { param: String, path: PathBuf },
}

/// The record in use, shared between clones (FMU states) of an instance.
#[derive(Clone, Debug)]
struct Built {
    source: Source,
    record: Arc<WindRecord>,
    /// FNV-1a 64 of the record's node times, speeds and slopes: a restored
    /// state checks that a reloaded wind file is the one it was saved with.
    fingerprint: u64,
}

#[derive(Clone, Debug)]
pub struct TurbulentWind {
    v: Vars,
    /// The unpacked `resources/` folder, for relative `wind_file` paths.
    resource_dir: Option<PathBuf>,
    built: Option<Built>,
    /// Communication time \[s\] of the current outputs.
    time: f64,
    /// The warning on the run outliving the record has been given.
    warned_coverage: bool,
}

/// Refuses a Real parameter that is not finite and > 0.
fn positive(name: &str, unit: &str, x: f64) -> Result<(), String> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "parameter {name} = {x} {unit} must be a finite number > 0"
        ))
    }
}

fn fingerprint(r: &WindRecord) -> u64 {
    let mut h = fmu_export::Fnv1a::new();
    for i in 0..r.len() {
        h.write_f64(r.node_time(i).unwrap_or(f64::NAN));
        h.write_f64(r.node_speeds()[i]);
        h.write_f64(r.node_slopes()[i]);
    }
    h.finish()
}

impl TurbulentWind {
    /// Checks the parameters (by their FMU names) and returns the source of
    /// the record they define.
    fn source(&self) -> Result<Source, String> {
        let v = &self.v;
        positive("V_hub", "m/s", v.V_hub)?;
        positive("z_hub", "m", v.z_hub)?;
        if !(v.I_ref.is_finite() && v.I_ref >= 0.0) {
            return Err(format!(
                "parameter I_ref = {} must be a finite number >= 0 (IEC classes: 0.16 A, 0.14 B, 0.12 C)",
                v.I_ref
            ));
        }
        if v.seed < 0 {
            return Err(format!(
                "parameter seed = {} must be >= 0 (it seeds the phase generator as an unsigned number)",
                v.seed
            ));
        }
        positive("T_record", "s", v.T_record)?;
        positive("dt_synthesis", "s", v.dt_synthesis)?;
        if !(v.rotor_diameter.is_finite() && v.rotor_diameter >= 0.0) {
            return Err(format!(
                "parameter rotor_diameter = {} m must be a finite number >= 0 (0 = the wind at the hub point)",
                v.rotor_diameter
            ));
        }
        let file = v.wind_file.trim();
        if file.is_empty() {
            return Ok(Source::Synthesis(NtmParams {
                v_hub: v.V_hub,
                z_hub: v.z_hub,
                i_ref: v.I_ref,
                seed: v.seed as u64,
                t_record: v.T_record,
                dt: v.dt_synthesis,
                rotor_diameter: v.rotor_diameter,
            }));
        }
        self.file_source(file)
    }

    /// The source of a `wind_file` value: resolved as at initialization.
    fn file_source(&self, file: &str) -> Result<Source, String> {
        fmu_export::resolve_resource_file("wind_file", file, self.resource_dir.as_deref()).map(
            |path| Source::File {
                param: file.to_owned(),
                path,
            },
        )
    }

    fn build(source: Source) -> Result<Built, String> {
        let record = match &source {
            Source::Synthesis(p) => {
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
                })?
            }
            Source::File { path, .. } => {
                wind_file::load_wind_file(path).map_err(|e| format!("wind_file refused: {e}"))?
            }
        };
        Ok(Built {
            fingerprint: fingerprint(&record),
            record: Arc::new(record),
            source,
        })
    }

    /// Sets the outputs to the record at `t`: allocation-free.
    fn write_outputs(&mut self, t: f64) {
        if let Some(b) = &self.built {
            let (v, dv) = b.record.eval(t);
            self.v.v = v;
            self.v.dv_dt = dv;
        }
    }

    fn write_calculated(&mut self) {
        self.v.sigma_1 = kaimal::sigma_1(self.v.V_hub, self.v.I_ref);
        self.v.L_1 = kaimal::kaimal_length(self.v.z_hub);
    }

    /// Warns (once) when the run reaches beyond what the record covers.
    fn check_coverage(&mut self, env: &Environment, report: &mut dyn Report) {
        let Some(b) = &self.built else { return };
        let r = &b.record;
        let (first, last) = (r.start_time(), r.start_time() + r.duration());
        let start = env.start_time;
        let stop = env.stop_time.unwrap_or(start);
        let slack = 1e-9 * last.abs().max(1.0);
        if start >= first - slack && stop <= last + slack {
            return;
        }
        self.warned_coverage = true;
        match (&b.source, r.continuation()) {
            (Source::Synthesis(_), _) | (_, Continuation::Periodic) => report.warning(&format!(
                "the run [{start}, {stop}] s is longer than the synthesised record [{first}, {last}] s \
                 (T_record = {} s): the wind repeats periodically; raise T_record for an \
                 aperiodic series",
                self.v.T_record
            )),
            (Source::File { path, .. }, Continuation::Held) => report.warning(&format!(
                "the run [{start}, {stop}] s reaches beyond the samples of {} [{first}, {last}] s: \
                 the first / last wind speed is held there with dv_dt = 0",
                fmu_export::shown_path(path)
            )),
        }
    }
}

impl Model for TurbulentWind {
    type Vars = Vars;

    fn new(v: Vars, env: &Environment) -> Self {
        Self {
            v,
            resource_dir: env.resource_dir.clone(),
            built: None,
            time: env.start_time,
            warned_coverage: false,
        }
    }
    fn vars(&self) -> &Vars {
        &self.v
    }
    fn vars_mut(&mut self) -> &mut Vars {
        &mut self.v
    }

    fn initialize(&mut self, env: &Environment, report: &mut dyn Report) -> Result<(), String> {
        if env.resource_dir.is_some() {
            self.resource_dir.clone_from(&env.resource_dir);
        }
        let source = self.source()?;
        // Initialization may be called several times: rebuild only on a change.
        if self.built.as_ref().map(|b| &b.source) != Some(&source) {
            let built = Self::build(source)?;
            if report.events_enabled() {
                let r = &built.record;
                let (mean, std) = r.mean_and_std();
                let what = match &built.source {
                    Source::Synthesis(p) => format!("IEC 61400-1 NTM record, seed {}", p.seed),
                    Source::File { path, .. } => {
                        format!("wind file {}", fmu_export::shown_path(path))
                    }
                };
                report.event(&format!(
                    "{what}: {} nodes over [{}, {}] s, mean {mean:.6} m/s, standard deviation {std:.6} m/s",
                    r.len(),
                    r.start_time(),
                    r.start_time() + r.duration()
                ));
            }
            self.built = Some(built);
        }
        self.write_calculated();
        if !self.warned_coverage {
            self.check_coverage(env, report);
        }
        self.time = env.start_time;
        self.write_outputs(self.time);
        Ok(())
    }

    fn update_outputs(&mut self, _report: &mut dyn Report) {
        self.write_outputs(self.time);
    }

    fn do_step(&mut self, t: f64, h: f64, _report: &mut dyn Report) -> Result<(), String> {
        if self.built.is_none() {
            return Err("the model is not initialized".into());
        }
        let t_end = t + h;
        self.write_outputs(t_end);
        self.time = t_end;
        Ok(())
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.f64(&self.time);
        w.bool(&self.warned_coverage);
        w.bool(&self.built.is_some());
        w.u64(self.built.as_ref().map_or(0, |b| b.fingerprint));
        // The source the record was built from, not the variables: those may have
        // been changed (in initialization mode) after the record was built.
        if let Some(b) = &self.built {
            match &b.source {
                Source::Synthesis(p) => {
                    w.bool(&true);
                    w.f64s(&[
                        p.v_hub,
                        p.z_hub,
                        p.i_ref,
                        p.t_record,
                        p.dt,
                        p.rotor_diameter,
                    ]);
                    w.u64(p.seed);
                }
                // The parameter as given: a restored state resolves it against
                // the resources folder of the instance it is restored into.
                Source::File { param, .. } => {
                    w.bool(&false);
                    w.str(param);
                }
            }
        }
    }

    /// Past initialization: the parameters as `initialize` checks them, and a
    /// record built.
    fn check_restored(&self, _env: &Environment) -> Result<(), String> {
        self.source()?;
        if self.built.is_none() {
            return Err("the model holds no wind record".into());
        }
        Ok(())
    }

    /// Rebuilds the record from the saved source, with the checks of
    /// initialization: the synthesis parameters are validated again (and its
    /// buffers allocated fallibly), a wind file is resolved against this
    /// instance's resources folder and read as at initialization (a regular
    /// file within the size limit; see [`wind_file::load_wind_file`]) and must
    /// be the one the state was saved with. The restored time must be finite.
    fn load_state(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        let time = r.f64()?;
        if !time.is_finite() {
            return Err(StateError::Invalid(format!(
                "the model's time {time} s is not finite"
            )));
        }
        self.time = time;
        self.warned_coverage = r.bool()?;
        let initialized = r.bool()?;
        let saved_fingerprint = r.u64()?;
        self.built = None;
        if initialized {
            let source = if r.bool()? {
                let [v_hub, z_hub, i_ref, t_record, dt, rotor_diameter] = r.f64s::<6>()?;
                let seed = r.u64()?;
                Ok(Source::Synthesis(NtmParams {
                    v_hub,
                    z_hub,
                    i_ref,
                    seed,
                    t_record,
                    dt,
                    rotor_diameter,
                }))
            } else {
                let file = r.string()?;
                if file.trim() != file || file.is_empty() {
                    return Err(StateError::Invalid(format!(
                        "wind_file {} is not a value the model was built from",
                        fmu_export::excerpt(&file)
                    )));
                }
                self.file_source(&file)
            };
            let rebuild = || -> Result<Built, String> {
                let built = Self::build(source?)?;
                // (A synthesis is not compared: its last bits may differ
                // between machines with different FFT instruction sets.)
                if let Source::File { path, .. } = &built.source {
                    if built.fingerprint != saved_fingerprint {
                        return Err(format!(
                            "wind file {} differs from the one the state was saved with",
                            fmu_export::shown_path(path)
                        ));
                    }
                }
                Ok(built)
            };
            let built = rebuild()
                .map_err(|e| StateError::Invalid(format!("cannot rebuild the wind record: {e}")))?;
            self.built = Some(built);
        }
        Ok(())
    }
}

fmu_export::export_fmi2!(TurbulentWind);

#[cfg(test)]
mod tests;

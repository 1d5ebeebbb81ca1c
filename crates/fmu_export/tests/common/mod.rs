//! A tiny model for the export layer's own tests: one variable of each type
//! and causality the layer distinguishes, and a step that can fail or panic
//! on request.
#![allow(dead_code)]

use fmu_export::{
    Causality, Environment, Model, Report, StateError, StateReader, StateWriter, VarInfo, VarTable,
    VarType, Variability,
};

pub mod vr {
    /// Real input u.
    pub const U: u32 = 0;
    /// Tunable Real parameter k.
    pub const K: u32 = 1;
    /// Real output y = k u + x.
    pub const Y: u32 = 2;
    /// Fixed Real parameter x0, the start of the state x.
    pub const X0: u32 = 3;
    /// Integer input n and output m = n + 1.
    pub const N: u32 = 4;
    pub const M: u32 = 5;
    /// Boolean input b and output nb = !b.
    pub const B: u32 = 6;
    pub const NB: u32 = 7;
    /// String parameter label.
    pub const LABEL: u32 = 8;
}

static VARIABLES: [VarInfo; 9] = {
    use Causality::*;
    use VarType::*;
    use Variability::*;
    [
        VarInfo::new("u", vr::U, Real, Input, Continuous),
        VarInfo::new("k", vr::K, Real, Parameter, Tunable),
        VarInfo::new("y", vr::Y, Real, Output, Continuous),
        VarInfo::new("x0", vr::X0, Real, Parameter, Fixed),
        VarInfo::new("n", vr::N, Integer, Input, Discrete),
        VarInfo::new("m", vr::M, Integer, Output, Discrete),
        VarInfo::new("b", vr::B, Boolean, Input, Discrete),
        VarInfo::new("nb", vr::NB, Boolean, Output, Discrete),
        VarInfo::new("label", vr::LABEL, String, Parameter, Fixed),
    ]
};

#[derive(Clone, Debug, PartialEq)]
pub struct Vars {
    pub u: f64,
    pub k: f64,
    pub y: f64,
    pub x0: f64,
    pub n: i32,
    pub m: i32,
    pub b: bool,
    pub nb: bool,
    pub label: String,
}

impl Default for Vars {
    fn default() -> Self {
        Vars {
            u: 1.0,
            k: 2.0,
            y: 0.0,
            x0: 0.5,
            n: 0,
            m: 0,
            b: false,
            nb: false,
            label: "tiny".into(),
        }
    }
}

impl VarTable for Vars {
    const MODEL_IDENTIFIER: &'static str = "Tiny";
    const GUID: &'static str = "{7e5a1c9e-0000-4000-8000-000000000001}";
    fn variables() -> &'static [VarInfo] {
        &VARIABLES
    }
    fn get_real(&self, vr: u32) -> Option<f64> {
        match vr {
            vr::U => Some(self.u),
            vr::K => Some(self.k),
            vr::Y => Some(self.y),
            vr::X0 => Some(self.x0),
            _ => None,
        }
    }
    fn set_real(&mut self, vr: u32, value: f64) -> bool {
        match vr {
            vr::U => self.u = value,
            vr::K => self.k = value,
            vr::Y => self.y = value,
            vr::X0 => self.x0 = value,
            _ => return false,
        }
        true
    }
    fn get_integer(&self, vr: u32) -> Option<i32> {
        match vr {
            vr::N => Some(self.n),
            vr::M => Some(self.m),
            _ => None,
        }
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> bool {
        match vr {
            vr::N => self.n = value,
            vr::M => self.m = value,
            _ => return false,
        }
        true
    }
    fn get_boolean(&self, vr: u32) -> Option<bool> {
        match vr {
            vr::B => Some(self.b),
            vr::NB => Some(self.nb),
            _ => None,
        }
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> bool {
        match vr {
            vr::B => self.b = value,
            vr::NB => self.nb = value,
            _ => return false,
        }
        true
    }
    fn get_string(&self, vr: u32) -> Option<&str> {
        (vr == vr::LABEL).then_some(self.label.as_str())
    }
    fn set_string(&mut self, vr: u32, value: &str) -> bool {
        if vr != vr::LABEL {
            return false;
        }
        self.label = value.to_owned();
        true
    }
    fn save(&self, w: &mut StateWriter) {
        w.f64s(&[self.u, self.k, self.y, self.x0]);
        w.i32(&self.n);
        w.i32(&self.m);
        w.bool(&self.b);
        w.bool(&self.nb);
        w.str(&self.label);
    }
    fn load(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        [self.u, self.k, self.y, self.x0] = r.f64s()?;
        self.n = r.i32()?;
        self.m = r.i32()?;
        self.b = r.bool()?;
        self.nb = r.bool()?;
        self.label = r.string()?;
        Ok(())
    }
}

/// dx/dt = u over each step (explicit), y = k u + x. An input of
/// [`FAIL_INPUT`] makes the step fail; one of [`PANIC_INPUT`] makes it panic.
#[derive(Clone, Default)]
pub struct Tiny {
    pub x: f64,
}

pub const PANIC_INPUT: f64 = -999.0;
pub const FAIL_INPUT: f64 = -998.0;

fn outputs(v: &mut Vars, x: f64) {
    v.y = v.k * v.u + x;
    v.m = v.n.wrapping_add(1);
    v.nb = !v.b;
}

impl Model for Tiny {
    type Vars = Vars;
    type State = f64;
    fn start(&mut self, v: &mut Vars, _: &Environment, _: &mut dyn Report) -> Result<(), String> {
        self.x = v.x0;
        outputs(v, self.x);
        Ok(())
    }
    fn update_outputs(&mut self, v: &mut Vars, _: &mut dyn Report) {
        outputs(v, self.x);
    }
    fn do_step(&mut self, v: &mut Vars, _t: f64, h: f64, _: &mut dyn Report) -> Result<(), String> {
        if v.u == PANIC_INPUT {
            panic!("the tiny model panics on request");
        }
        if v.u == FAIL_INPUT {
            return Err(format!("input u = {} fails the step", v.u));
        }
        self.x += h * v.u;
        outputs(v, self.x);
        Ok(())
    }
    fn state(&self) -> f64 {
        self.x
    }
    fn set_state(&mut self, _: &Vars, x: f64) -> Result<(), String> {
        self.x = x;
        Ok(())
    }
}

//! The FMI 3.0 half of the reader: `fmi3ModelDescription.xsd` and the files it
//! includes (fmi3InterfaceType, fmi3Unit, fmi3Type, fmi3Variable,
//! fmi3VariableDependency, fmi3Annotation, fmi3AttributeGroups), checked as
//! strictly as FMI 2.0: every element and attribute of the schema and nothing
//! else, values of their types, the schema's order, plus what the standard's
//! text requires and a master relies on (unique names and value references,
//! exactly one independent variable, `<ModelStructure>` and `derivative`
//! naming existing value references, a `declaredType` that exists and has the
//! variable's type).
//!
//! The result is the same [`ModelDescription`]: Float64, Int32, Boolean and
//! String scalars become Real, Integer, Boolean and String variables, the
//! instantiation token the `guid`, and `<ModelStructure>`'s value references
//! indices into `variables`. The variables a master exchanging those four
//! types cannot use (the other types, arrays, structural parameters) are
//! checked too and listed in [`ModelDescription::unsupported`].

use std::collections::{HashMap, HashSet};

use super::{
    opt, parse_bool, parse_double, quote, req, Attr, Causality, Checker, Element, Kind,
    ModelDescription, Unsupported, VarType, Variability, Variable, NAME_AND_DESCRIPTION, NO_ATTRS,
};
use Kind::{Boolean, Double, Text, UnsignedInt};

/// Whether an `fmiVersion` is FMI 3.0's (`3.0`, or a release such as `3.0.1`).
pub(crate) fn is_fmi3(version: &str) -> bool {
    version == "3.0" || version.starts_with("3.0.")
}

const ROOT_ATTRS: &[Attr] = &[
    req("fmiVersion", Text),
    req("modelName", Text),
    req("instantiationToken", Text),
    opt("description", Text),
    opt("author", Text),
    opt("version", Text),
    opt("copyright", Text),
    opt("license", Text),
    opt("generationTool", Text),
    opt("generationDateAndTime", Text),
    opt(
        "variableNamingConvention",
        Kind::OneOf(&["flat", "structured"]),
    ),
];

const ROOT_CHILDREN: &[&str] = &[
    "ModelExchange",
    "CoSimulation",
    "ScheduledExecution",
    "UnitDefinitions",
    "TypeDefinitions",
    "LogCategories",
    "DefaultExperiment",
    "ModelVariables",
    "ModelStructure",
    "Annotations",
];

/// fmi3InterfaceType's attributes, then each interface's own.
const INTERFACE_ATTRS: &[Attr] = &[
    req("modelIdentifier", Text),
    opt("needsExecutionTool", Boolean),
    opt("canBeInstantiatedOnlyOncePerProcess", Boolean),
    opt("canGetAndSetFMUState", Boolean),
    opt("canSerializeFMUState", Boolean),
    opt("providesDirectionalDerivatives", Boolean),
    opt("providesAdjointDerivatives", Boolean),
    opt("providesPerElementDependencies", Boolean),
];
const ME_ATTRS: &[Attr] = &[
    opt("needsCompletedIntegratorStep", Boolean),
    opt("providesEvaluateDiscreteStates", Boolean),
];
const CS_ATTRS: &[Attr] = &[
    opt("canHandleVariableCommunicationStepSize", Boolean),
    opt("fixedInternalStepSize", Double),
    opt("maxOutputDerivativeOrder", UnsignedInt),
    opt("recommendedIntermediateInputSmoothness", Kind::Int),
    opt("providesIntermediateUpdate", Boolean),
    opt("mightReturnEarlyFromDoStep", Boolean),
    opt("canReturnEarlyAfterIntermediateUpdate", Boolean),
    opt("hasEventMode", Boolean),
    opt("providesEvaluateDiscreteStates", Boolean),
];

const BASE_UNIT_ATTRS: &[Attr] = &[
    opt("kg", Kind::Int),
    opt("m", Kind::Int),
    opt("s", Kind::Int),
    opt("A", Kind::Int),
    opt("K", Kind::Int),
    opt("mol", Kind::Int),
    opt("cd", Kind::Int),
    opt("rad", Kind::Int),
    opt("factor", Double),
    opt("offset", Double),
];
const DISPLAY_UNIT_ATTRS: &[Attr] = &[
    req("name", Text),
    opt("factor", Double),
    opt("offset", Double),
    opt("inverse", Boolean),
];

const DEFAULT_EXPERIMENT_ATTRS: &[Attr] = &[
    opt("startTime", Double),
    opt("stopTime", Double),
    opt("tolerance", Double),
    opt("stepSize", Double),
];

const CAUSALITIES: &[&str] = &[
    "parameter",
    "calculatedParameter",
    "input",
    "output",
    "local",
    "independent",
    "structuralParameter",
];

/// fmi3AbstractVariable's attributes (and fmi3ArrayableVariable's, fmi3TypedVariable's).
const VARIABLE_ATTRS: &[Attr] = &[
    req("name", Text),
    req("valueReference", UnsignedInt),
    opt("description", Text),
    opt("causality", Kind::OneOf(CAUSALITIES)),
    opt(
        "variability",
        Kind::OneOf(&["constant", "fixed", "tunable", "discrete", "continuous"]),
    ),
    opt("canHandleMultipleSetPerTimeInstant", Boolean),
    opt("clocks", Kind::UnsignedInts),
    opt("intermediateUpdate", Boolean),
    opt("previous", UnsignedInt),
    opt("declaredType", Text),
    opt("initial", Kind::OneOf(&["exact", "approx", "calculated"])),
];

const CLOCK_ATTRS: &[Attr] = &[
    opt("canBeDeactivated", Boolean),
    opt("priority", UnsignedInt),
    req(
        "intervalVariability",
        Kind::OneOf(&[
            "constant",
            "fixed",
            "tunable",
            "changing",
            "countdown",
            "triggered",
        ]),
    ),
    opt("intervalDecimal", Double),
    opt("shiftDecimal", Double),
    opt("supportsFraction", Boolean),
    opt("resolution", Kind::Integer(0, u64::MAX as i128)),
    opt("intervalCounter", Kind::Integer(0, u64::MAX as i128)),
    opt("shiftCounter", Kind::Integer(0, u64::MAX as i128)),
];

/// The FMI 3.0 variable types and their values' ranges.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Ty {
    Float32,
    Float64,
    Int(i128, i128),
    Boolean,
    String,
    Binary,
    Enumeration,
    Clock,
}

fn ty_of(tag: &str) -> Option<Ty> {
    Some(match tag {
        "Float32" => Ty::Float32,
        "Float64" => Ty::Float64,
        "Int8" => Ty::Int(i8::MIN as i128, i8::MAX as i128),
        "UInt8" => Ty::Int(0, u8::MAX as i128),
        "Int16" => Ty::Int(i16::MIN as i128, i16::MAX as i128),
        "UInt16" => Ty::Int(0, u16::MAX as i128),
        "Int32" => Ty::Int(i32::MIN as i128, i32::MAX as i128),
        "UInt32" => Ty::Int(0, u32::MAX as i128),
        "Int64" => Ty::Int(i64::MIN as i128, i64::MAX as i128),
        "UInt64" => Ty::Int(0, u64::MAX as i128),
        "Boolean" => Ty::Boolean,
        "String" => Ty::String,
        "Binary" => Ty::Binary,
        "Enumeration" => Ty::Enumeration,
        "Clock" => Ty::Clock,
        _ => return None,
    })
}

const TYPE_TAGS: &str =
    "Float32, Float64, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Boolean, String, Binary, Enumeration or Clock";

/// The attributes of type `ty` beyond the common ones: in a `<...Type>` of
/// `<TypeDefinitions>` (`in_variable = false`) or in a variable (which adds
/// `start`, and for floats `derivative` and `reinit`).
fn type_attrs(ty: Ty, in_variable: bool) -> Vec<Attr> {
    const LONG: (i128, i128) = (i64::MIN as i128, i64::MAX as i128);
    let mut attrs = match ty {
        Ty::Float32 | Ty::Float64 => vec![
            opt("quantity", Text),
            opt("unit", Text),
            opt("displayUnit", Text),
            opt("relativeQuantity", Boolean),
            opt("unbounded", Boolean),
            opt("min", Double),
            opt("max", Double),
            opt("nominal", Double),
        ],
        Ty::Int(lo, hi) => vec![
            opt("quantity", Text),
            opt("min", Kind::Integer(lo, hi)),
            opt("max", Kind::Integer(lo, hi)),
        ],
        Ty::Enumeration => vec![
            opt("quantity", Text),
            opt("min", Kind::Integer(LONG.0, LONG.1)),
            opt("max", Kind::Integer(LONG.0, LONG.1)),
        ],
        Ty::Boolean | Ty::String => vec![],
        Ty::Binary => vec![
            opt("mimeType", Text),
            opt("maxSize", Kind::Integer(0, u64::MAX as i128)),
        ],
        Ty::Clock => CLOCK_ATTRS
            .iter()
            .map(|a| Attr {
                name: a.name,
                kind: a.kind,
                required: a.required,
            })
            .collect(),
    };
    if in_variable {
        match ty {
            Ty::Float32 | Ty::Float64 => {
                attrs.push(opt("start", Kind::Doubles));
                attrs.push(opt("derivative", UnsignedInt));
                attrs.push(opt("reinit", Boolean));
            }
            Ty::Int(lo, hi) => attrs.push(opt("start", Kind::Integers(lo, hi))),
            Ty::Enumeration => attrs.push(opt("start", Kind::Integers(LONG.0, LONG.1))),
            Ty::Boolean => attrs.push(opt("start", Kind::Booleans)),
            Ty::String | Ty::Binary | Ty::Clock => {}
        }
    }
    attrs
}

const UNKNOWN_ATTRS: &[Attr] = &[
    req("valueReference", UnsignedInt),
    opt("dependencies", Kind::UnsignedInts),
    opt(
        "dependenciesKind",
        Kind::ListOf(&[
            "independent",
            "constant",
            "fixed",
            "tunable",
            "discrete",
            "dependent",
        ]),
    ),
    opt("annotations", Text),
];

const STRUCTURE_ORDER: &[&str] = &[
    "Output",
    "ContinuousStateDerivative",
    "ClockedState",
    "InitialUnknown",
    "EventIndicator",
];

/// A type of `<TypeDefinitions>`.
struct TypeDef {
    ty: Ty,
    tag: String,
    unit: Option<String>,
    min: Option<f64>,
    max: Option<f64>,
    items: Vec<crate::EnumItem>,
}

impl Checker<'_> {
    /// `<Annotations>`: `<Annotation type="...">` elements with any content.
    fn annotations3(&self, el: &Element) -> Result<(), String> {
        self.attrs(el, NO_ATTRS)?;
        self.only_children(el, &["Annotation"])?;
        if el.children.is_empty() {
            return Err(self.error(el, "needs at least one <Annotation>"));
        }
        for a in &el.children {
            self.attrs(a, &[req("type", Text)])?;
        }
        Ok(())
    }

    /// Children of `el` from `allowed`, in that order (each repeatable), an
    /// `<Annotations>` checked where it is allowed.
    fn ordered(&self, el: &Element, allowed: &[&str]) -> Result<(), String> {
        self.only_children(el, allowed)?;
        let mut last = 0;
        for c in &el.children {
            let pos = allowed.iter().position(|a| *a == c.name).unwrap_or(0);
            if pos < last {
                return Err(self.error(
                    c,
                    format!(
                        "out of order (the schema's order is {})",
                        allowed.join(", ")
                    ),
                ));
            }
            last = pos;
        }
        let annotations: Vec<_> = el
            .children
            .iter()
            .filter(|c| c.name == "Annotations")
            .collect();
        if let [_, second, ..] = annotations.as_slice() {
            return Err(self.error(second, "more than one <Annotations>"));
        }
        for a in annotations {
            self.annotations3(a)?;
        }
        Ok(())
    }

    fn interface3(&self, el: &Element, own: &[Attr]) -> Result<(), String> {
        let attrs: Vec<Attr> = INTERFACE_ATTRS
            .iter()
            .chain(own)
            .map(|a| Attr {
                name: a.name,
                kind: a.kind,
                required: a.required,
            })
            .collect();
        self.attrs(el, &attrs)?;
        self.ordered(el, &["Annotations"])
    }

    fn unit_definitions3(&self, el: &Element) -> Result<Vec<String>, String> {
        self.attrs(el, NO_ATTRS)?;
        self.only_children(el, &["Unit"])?;
        if el.children.is_empty() {
            return Err(self.error(el, "needs at least one <Unit>"));
        }
        let mut names = Vec::new();
        for unit in &el.children {
            self.attrs(unit, &[req("name", Text)])?;
            self.ordered(unit, &["Annotations", "BaseUnit", "DisplayUnit"])?;
            if unit
                .children
                .iter()
                .filter(|c| c.name == "BaseUnit")
                .count()
                > 1
            {
                return Err(self.error(unit, "more than one <BaseUnit>"));
            }
            for c in &unit.children {
                match c.name.as_str() {
                    "BaseUnit" => {
                        self.attrs(c, BASE_UNIT_ATTRS)?;
                        self.only_children(c, &[])?;
                    }
                    "DisplayUnit" => {
                        self.attrs(c, DISPLAY_UNIT_ATTRS)?;
                        self.ordered(c, &["Annotations"])?;
                    }
                    _ => {}
                }
            }
            names.push(unit.get("name").unwrap_or_default().to_owned());
        }
        Ok(names)
    }

    fn type_definitions3(&self, el: &Element) -> Result<HashMap<String, TypeDef>, String> {
        self.attrs(el, NO_ATTRS)?;
        let mut types = HashMap::new();
        if el.children.is_empty() {
            return Err(self.error(el, "needs at least one type definition"));
        }
        for t in &el.children {
            let ty = t.name.strip_suffix("Type").and_then(ty_of).ok_or_else(|| {
                self.error(
                    t,
                    "not a type definition (Float64Type, Int32Type, EnumerationType, ...)",
                )
            })?;
            let mut attrs = vec![req("name", Text), opt("description", Text)];
            attrs.extend(type_attrs(ty, false));
            self.attrs(t, &attrs)?;
            if ty == Ty::Enumeration {
                self.ordered(t, &["Annotations", "Item"])?;
                let items: Vec<_> = t.children.iter().filter(|c| c.name == "Item").collect();
                if items.is_empty() {
                    return Err(self.error(t, "needs at least one <Item>"));
                }
                for item in items {
                    self.attrs(
                        item,
                        &[
                            req("name", Text),
                            req("value", Kind::Integer(i64::MIN as i128, i64::MAX as i128)),
                            opt("description", Text),
                        ],
                    )?;
                    self.ordered(item, &["Annotations"])?;
                }
            } else {
                self.ordered(t, &["Annotations"])?;
            }
            let items = crate::enum_items(t);
            let def = TypeDef {
                ty,
                tag: t.name.clone(),
                unit: t.get("unit").map(str::to_owned),
                min: t.get("min").and_then(parse_double),
                max: t.get("max").and_then(parse_double),
                items,
            };
            if types
                .insert(t.get("name").unwrap_or_default().to_owned(), def)
                .is_some()
            {
                return Err(self.error(t, "duplicate type definition name"));
            }
        }
        Ok(types)
    }

    /// One variable: its checked form, or why the master cannot use it.
    fn variable3(
        &self,
        el: &Element,
        types: &HashMap<String, TypeDef>,
    ) -> Result<Result<Variable, Unsupported>, String> {
        let ty = ty_of(&el.name)
            .ok_or_else(|| self.error(el, format!("not a variable type (expected {TYPE_TAGS})")))?;
        let mut attrs: Vec<Attr> = VARIABLE_ATTRS
            .iter()
            .map(|a| Attr {
                name: a.name,
                kind: a.kind,
                required: a.required || (a.name == "declaredType" && ty == Ty::Enumeration),
            })
            .collect();
        attrs.extend(type_attrs(ty, true));
        self.attrs(el, &attrs)?;
        let children: &[&str] = match ty {
            Ty::String | Ty::Binary => &["Annotations", "Dimension", "Start", "Alias"],
            Ty::Clock => &["Annotations", "Alias"],
            _ => &["Annotations", "Dimension", "Alias"],
        };
        self.ordered(el, children)?;
        for c in &el.children {
            match c.name.as_str() {
                "Dimension" => {
                    self.attrs(
                        c,
                        &[
                            opt("start", Kind::Integer(0, u64::MAX as i128)),
                            opt("valueReference", UnsignedInt),
                        ],
                    )?;
                    self.only_children(c, &[])?;
                }
                "Start" => {
                    self.attrs(c, &[req("value", Text)])?;
                    self.only_children(c, &[])?;
                }
                "Alias" => {
                    let mut a = vec![req("name", Text), opt("description", Text)];
                    if matches!(ty, Ty::Float32 | Ty::Float64) {
                        a.push(opt("displayUnit", Text));
                    }
                    self.attrs(c, &a)?;
                    self.ordered(c, &["Annotations"])?;
                }
                _ => {}
            }
        }
        let declared = match el.get("declaredType") {
            None => None,
            Some(t) => {
                let d = types.get(t).ok_or_else(|| {
                    self.error(el, format!("declaredType {} is not defined", quote(t)))
                })?;
                if d.ty != ty {
                    return Err(self.error(
                        el,
                        format!(
                            "declaredType {} is a <{}>, not a {} type",
                            quote(t),
                            d.tag,
                            el.name
                        ),
                    ));
                }
                Some(d)
            }
        };
        let name = el.get("name").unwrap_or_default().to_owned();
        let causality = el.get("causality").map(str::trim).unwrap_or("local");
        let unsupported = |why: String| {
            Ok(Err(Unsupported {
                name: name.clone(),
                why,
            }))
        };
        let var_type = match ty {
            Ty::Float64 => VarType::Real,
            Ty::Int(lo, hi) if (lo, hi) == (i32::MIN as i128, i32::MAX as i128) => VarType::Integer,
            Ty::Boolean => VarType::Boolean,
            Ty::String => VarType::String,
            // Exchanged through fmi3GetInt64/fmi3SetInt64, as an Integer within its items.
            Ty::Enumeration => VarType::Enumeration,
            _ => {
                return unsupported(format!(
                "an FMI 3.0 {} variable (the master exchanges Float64, Int32, Enumeration, Boolean and String)",
                el.name
            ))
            }
        };
        if el.children.iter().any(|c| c.name == "Dimension") {
            return unsupported("an array (the master exchanges scalars)".into());
        }
        if causality == "structuralParameter" {
            return unsupported(
                "a structural parameter (set in configuration mode, which the master does not use)"
                    .into(),
            );
        }
        let start = if ty == Ty::String {
            el.children
                .iter()
                .find(|c| c.name == "Start")
                .and_then(|c| c.get("value"))
                .map(str::to_owned)
        } else {
            el.get("start").map(str::to_owned)
        };
        if start
            .as_deref()
            .is_some_and(|s| ty != Ty::String && s.split_whitespace().count() != 1)
        {
            return Err(self.error(el, "a scalar has one start value"));
        }
        let variability = el
            .get("variability")
            .map(str::trim)
            .unwrap_or(if ty == Ty::Float64 {
                "continuous"
            } else {
                "discrete"
            });
        // An Enumeration's range defaults to its items' (FMI 3.0, 2.4.7.4).
        let bound = |k: &str| {
            el.get(k)
                .and_then(parse_double)
                .or_else(|| declared.and_then(|d| if k == "min" { d.min } else { d.max }))
                .or_else(|| {
                    let values = declared?.items.iter().map(|i| i.value);
                    if k == "min" {
                        values.min()
                    } else {
                        values.max()
                    }
                    .map(|v| v as f64)
                })
        };
        Ok(Ok(Variable {
            name,
            value_reference: el
                .get("valueReference")
                .and_then(|v| v.trim().parse().ok())
                .unwrap_or_default(),
            var_type,
            causality: Causality::parse(causality).unwrap_or(Causality::Local),
            variability: Variability::parse(variability).unwrap_or(Variability::Continuous),
            initial: el.get("initial").map(str::to_owned),
            unit: el
                .get("unit")
                .map(str::to_owned)
                .or_else(|| declared.and_then(|d| d.unit.clone())),
            display_unit: el.get("displayUnit").map(str::to_owned),
            start: start.map(|s| s.trim().to_owned()),
            min: bound("min"),
            max: bound("max"),
            description: el.get("description").map(str::to_owned),
            annotations: Vec::new(),
            declared_type: el.get("declaredType").map(str::to_owned),
            items: declared.map(|d| d.items.clone()).unwrap_or_default(),
        }))
    }

    pub(crate) fn model_description_fmi3(
        &self,
        root: &Element,
    ) -> Result<ModelDescription, String> {
        self.attrs(root, ROOT_ATTRS)?;
        self.root_children(root, ROOT_CHILDREN)?;
        let child = |name: &str| root.children.iter().find(|c| c.name == name);
        let flag = |el: &Element, key: &str| el.get(key).and_then(parse_bool).unwrap_or(false);
        let mut md = ModelDescription {
            fmi_version: root.get("fmiVersion").unwrap_or_default().to_owned(),
            model_name: root.get("modelName").unwrap_or_default().to_owned(),
            guid: root
                .get("instantiationToken")
                .unwrap_or_default()
                .to_owned(),
            description: root.get("description").map(str::to_owned),
            ..ModelDescription::default()
        };
        if let Some(me) = child("ModelExchange") {
            self.interface3(me, ME_ATTRS)?;
            md.has_model_exchange = true;
        }
        if let Some(cs) = child("CoSimulation") {
            self.interface3(cs, CS_ATTRS)?;
            md.cs_model_identifier = cs.get("modelIdentifier").map(str::to_owned);
            md.can_handle_variable_step = flag(cs, "canHandleVariableCommunicationStepSize");
            md.can_get_and_set_fmu_state = flag(cs, "canGetAndSetFMUState");
            md.can_serialize_fmu_state = flag(cs, "canSerializeFMUState");
            md.can_be_instantiated_only_once_per_process =
                flag(cs, "canBeInstantiatedOnlyOncePerProcess");
        }
        if let Some(se) = child("ScheduledExecution") {
            self.interface3(se, &[])?;
        }
        if !md.has_model_exchange
            && md.cs_model_identifier.is_none()
            && child("ScheduledExecution").is_none()
        {
            return Err(self.error(
                root,
                "none of <ModelExchange>, <CoSimulation>, <ScheduledExecution> is present",
            ));
        }
        if let Some(units) = child("UnitDefinitions") {
            md.unit_names = self.unit_definitions3(units)?;
        }
        let types = match child("TypeDefinitions") {
            Some(t) => self.type_definitions3(t)?,
            None => HashMap::new(),
        };
        if let Some(categories) = child("LogCategories") {
            self.attrs(categories, NO_ATTRS)?;
            self.only_children(categories, &["Category"])?;
            if categories.children.is_empty() {
                return Err(self.error(categories, "needs at least one <Category>"));
            }
            for c in &categories.children {
                self.attrs(c, NAME_AND_DESCRIPTION)?;
                self.ordered(c, &["Annotations"])?;
                md.log_categories
                    .push(c.get("name").unwrap_or_default().to_owned());
            }
        }
        if let Some(de) = child("DefaultExperiment") {
            self.attrs(de, DEFAULT_EXPERIMENT_ATTRS)?;
            self.ordered(de, &["Annotations"])?;
            let num = |key: &str| de.get(key).and_then(parse_double);
            md.default_start = num("startTime");
            md.default_stop = num("stopTime");
            md.default_step = num("stepSize");
            md.default_tolerance = num("tolerance");
        }
        if let Some(a) = child("Annotations") {
            self.annotations3(a)?;
        }
        let Some(variables) = child("ModelVariables") else {
            return Err(self.error(root, "the required element <ModelVariables> is missing"));
        };
        self.attrs(variables, NO_ATTRS)?;
        // Every value reference and name, also of the variables the master cannot use.
        let mut vrs: HashMap<u32, Option<usize>> = HashMap::new();
        let mut names = HashSet::new();
        let mut independent = 0;
        for el in &variables.children {
            let v = self.variable3(el, &types)?;
            let name = el.get("name").unwrap_or_default().to_owned();
            if !names.insert(name) {
                return Err(self.error(el, "duplicate variable name"));
            }
            let vr: u32 = el
                .get("valueReference")
                .and_then(|v| v.trim().parse().ok())
                .unwrap_or_default();
            if el.get("causality").map(str::trim) == Some("independent") {
                independent += 1;
                if !matches!(el.name.as_str(), "Float32" | "Float64") {
                    return Err(self.error(el, "the independent variable must be a float"));
                }
                if el.get("start").is_some() {
                    return Err(self.error(el, "the independent variable has no start value"));
                }
            }
            let index = match v {
                Ok(v) => {
                    // FMI 3.0's aliases: other names (and display units) of the same
                    // value, as FMI 2.0's variables sharing a value reference.
                    let aliases: Vec<Variable> = el
                        .children
                        .iter()
                        .filter(|c| c.name == "Alias")
                        .map(|a| Variable {
                            name: a.get("name").unwrap_or_default().to_owned(),
                            description: a.get("description").map(str::to_owned),
                            display_unit: a
                                .get("displayUnit")
                                .map(str::to_owned)
                                .or_else(|| v.display_unit.clone()),
                            ..v.clone()
                        })
                        .collect();
                    md.by_name.insert(v.name.clone(), md.variables.len());
                    md.variables.push(v);
                    let index = md.variables.len();
                    for a in aliases {
                        if !names.insert(a.name.clone()) {
                            return Err(self
                                .error(el, format!("duplicate variable name {}", quote(&a.name))));
                        }
                        md.by_name.insert(a.name.clone(), md.variables.len());
                        md.variables.push(a);
                    }
                    Some(index)
                }
                Err(u) => {
                    md.unsupported.push(u);
                    None
                }
            };
            if vrs.insert(vr, index).is_some() {
                return Err(self.error(
                    el,
                    format!("value reference {vr} is another variable's too"),
                ));
            }
        }
        if independent != 1 {
            return Err(self.error(
                variables,
                format!(
                    "exactly one variable must have causality=\"independent\" ({independent} do)"
                ),
            ));
        }
        for el in &variables.children {
            if let Some(d) = el.get("derivative") {
                let ok = d.trim().parse::<u32>().is_ok_and(|v| vrs.contains_key(&v));
                if !ok {
                    return Err(self.error(
                        el,
                        format!("derivative {} is not a value reference", d.trim()),
                    ));
                }
            }
        }
        let Some(structure) = child("ModelStructure") else {
            return Err(self.error(root, "the required element <ModelStructure> is missing"));
        };
        self.attrs(structure, NO_ATTRS)?;
        self.ordered(structure, STRUCTURE_ORDER)?;
        for u in &structure.children {
            self.attrs(u, UNKNOWN_ATTRS)?;
            self.only_children(u, &[])?;
            let known = |v: &str| v.parse::<u32>().is_ok_and(|v| vrs.contains_key(&v));
            let vr = u.get("valueReference").unwrap_or_default().trim();
            if !known(vr) {
                return Err(self.error(u, format!("valueReference {vr} is not a variable")));
            }
            let deps: Vec<&str> = u
                .get("dependencies")
                .unwrap_or_default()
                .split_whitespace()
                .collect();
            if let Some(bad) = deps.iter().find(|d| !known(d)) {
                return Err(self.error(u, format!("dependency {bad} is not a value reference")));
            }
            if let Some(kinds) = u.get("dependenciesKind") {
                let n = kinds.split_whitespace().count();
                if n != deps.len() {
                    return Err(self.error(
                        u,
                        format!("{n} dependenciesKind for {} dependencies", deps.len()),
                    ));
                }
            }
            let index = vr.parse::<u32>().ok().and_then(|v| vrs[&v]);
            match (u.name.as_str(), index) {
                ("Output", Some(i)) => md.outputs.push(i),
                ("InitialUnknown", Some(i)) => md.initial_unknowns.push(i),
                _ => {}
            }
        }
        Ok(md)
    }
}

#[cfg(test)]
mod tests {
    use crate::{Causality, ModelDescription, VarType};

    const DOC: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{tok}">
  <CoSimulation modelIdentifier="M" canGetAndSetFMUState="true" hasEventMode="false"/>
  <UnitDefinitions><Unit name="s"><BaseUnit s="1"/><DisplayUnit name="ms" factor="1000" inverse="false"/></Unit></UnitDefinitions>
  <TypeDefinitions><Float64Type name="T" unit="s" min="0"/></TypeDefinitions>
  <LogCategories><Category name="logEvents"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.5"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" declaredType="T"><Alias name="x_ms" displayUnit="ms"/></Float64>
    <Int32 name="n" valueReference="2" causality="parameter" variability="fixed" start="3" min="1"/>
    <Int8 name="b" valueReference="3" causality="input" start="1"/>
    <String name="s" valueReference="4" causality="parameter" variability="fixed"><Start value="a b"/></String>
    <Float64 name="arr" valueReference="5" causality="output"><Dimension start="2"/></Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="2"/>
    <Output valueReference="5"/>
    <InitialUnknown valueReference="1"/>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn an_fmi3_document_becomes_the_same_model_description() {
        let md = ModelDescription::from_xml(DOC).unwrap();
        assert_eq!(
            (md.fmi_version.as_str(), md.guid.as_str()),
            ("3.0", "{tok}")
        );
        assert_eq!(md.cs_model_identifier.as_deref(), Some("M"));
        assert!(md.can_get_and_set_fmu_state && !md.can_serialize_fmu_state);
        let names: Vec<_> = md.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["time", "x", "x_ms", "n", "s"]);
        let alias = md.variable("x_ms").unwrap();
        assert_eq!(
            (alias.value_reference, alias.display_unit.as_deref()),
            (1, Some("ms"))
        );
        let x = md.variable("x").unwrap();
        assert_eq!(
            (x.var_type, x.unit.as_deref(), x.min),
            (VarType::Real, Some("s"), Some(0.0))
        );
        let n = md.variable("n").unwrap();
        assert_eq!(
            (n.var_type, n.causality, n.start.as_deref()),
            (VarType::Integer, Causality::Parameter, Some("3"))
        );
        assert_eq!(md.variable("s").unwrap().start.as_deref(), Some("a b"));
        assert_eq!(md.outputs, [2]);
        assert_eq!(md.initial_unknowns, [2]);
        let why: Vec<_> = md
            .unsupported
            .iter()
            .map(|u| {
                (
                    u.name.as_str(),
                    u.why.contains("Int8") || u.why.contains("array"),
                )
            })
            .collect();
        assert_eq!(why, [("b", true), ("arr", true)]);
        assert_eq!(md.default_step, Some(0.5));
    }

    #[test]
    fn what_the_fmi3_schema_refuses_is_refused_with_line_and_reason() {
        let cases = [
            (r#"guid="{x}" "#, "modelName=\"M\" guid=\"{x}\"", "guid"),
            (
                r#"canGetAndSetFMUState="true""#,
                "canGetAndSetFMUstate=\"true\"",
                "canGetAndSetFMUstate",
            ),
            (
                r#"start="1"/>"#,
                "start=\"300\"/>",
                "not a list of integers in [-128, 127]",
            ),
            (
                r#"valueReference="4""#,
                "valueReference=\"2\"",
                "another variable's",
            ),
            (
                r#"<Output valueReference="5"/>"#,
                "<Output valueReference=\"9\"/>",
                "9 is not a variable",
            ),
            (r#"declaredType="T""#, "declaredType=\"U\"", "not defined"),
            (
                r#"causality="independent""#,
                "causality=\"local\"",
                "exactly one",
            ),
            (
                r#"<InitialUnknown valueReference="1"/>"#,
                "<Unknown index=\"1\"/>",
                "not allowed",
            ),
        ];
        for (from, to, expected) in cases {
            let doc = if from.starts_with("guid") {
                DOC.replace(
                    "instantiationToken=\"{tok}\"",
                    "instantiationToken=\"{tok}\" guid=\"{x}\"",
                )
            } else {
                assert!(DOC.contains(from), "{from}");
                DOC.replacen(from, to, 1)
            };
            let e = ModelDescription::from_xml(&doc).unwrap_err();
            assert!(
                e.contains(expected) && e.starts_with("line "),
                "{from} -> {e}"
            );
        }
    }

    #[test]
    fn the_fmi2_reader_is_unchanged_for_fmi2_and_names_both_versions() {
        let e =
            ModelDescription::from_xml(&DOC.replace("fmiVersion=\"3.0\"", "fmiVersion=\"4.0\""))
                .unwrap_err();
        assert!(e.contains("only FMI 2.0 and 3.0"), "{e}");
    }
}

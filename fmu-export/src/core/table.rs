//! The variable table: what modelDescription.xml, get/set, the FMU snapshot and the
//! documentation all read. A table is checked when it is built, by a `const fn`, so a row
//! that names an unknown variable or repeats a value reference is a compile error rather than
//! a panic at the first fmi2Instantiate.
#![forbid(unsafe_code)]

use crate::core::error::FmuResult;

/// FMI 2.0 causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    /// Neither set nor meant for connections: the state derivatives of Model Exchange.
    Local,
}

/// FMI 2.0 variability of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// One item of an enumeration type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Item {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

/// An enumeration type of TypeDefinitions; its variables are set and read through
/// fmi2SetInteger and fmi2GetInteger, and only its items' values are accepted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Enumeration {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [Item],
}

impl Enumeration {
    pub fn item(&self, value: i32) -> Option<&'static Item> {
        self.items.iter().find(|i| i.value == value)
    }
}

/// The FMI type of a variable, with what only that type has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Type {
    /// A Real in SI `unit`; `display_unit` is one that the model's units declare for it.
    Real {
        unit: &'static str,
        display_unit: Option<&'static str>,
        min: Option<f64>,
        max: Option<f64>,
    },
    /// An Integer; the boundary refuses values outside `min`..=`max`.
    Integer {
        min: Option<i32>,
        max: Option<i32>,
    },
    Enumeration(&'static Enumeration),
    Boolean,
    String,
}

/// The C functions that carry a type's values: an Enumeration travels as an Integer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Carrier {
    Real,
    Integer,
    Boolean,
    String,
}

impl Carrier {
    pub fn name(self) -> &'static str {
        match self {
            Carrier::Real => "Real",
            Carrier::Integer => "Integer",
            Carrier::Boolean => "Boolean",
            Carrier::String => "String",
        }
    }
}

/// A family of C functions of one FMI version that carries the values of some types: the
/// 2.0 [`Carrier`]s, or the 3.0 ones (`fmi3::Wire3`, where an Enumeration travels as an Int64).
pub trait Wire: Copy {
    /// The type as the error messages name it.
    fn name(self) -> &'static str;
    fn carries(self, ty: &Type) -> bool;
}

impl Wire for Carrier {
    fn name(self) -> &'static str {
        Carrier::name(self)
    }

    fn carries(self, ty: &Type) -> bool {
        ty.carrier() == self
    }
}

impl Type {
    pub const fn carrier(&self) -> Carrier {
        match self {
            Type::Real { .. } => Carrier::Real,
            Type::Integer { .. } | Type::Enumeration(_) => Carrier::Integer,
            Type::Boolean => Carrier::Boolean,
            Type::String => Carrier::String,
        }
    }

    /// A Real with no bounds, in `unit`.
    pub const fn real(unit: &'static str, display_unit: Option<&'static str>) -> Type {
        Type::Real { unit, display_unit, min: None, max: None }
    }
}

/// A value of a variable, tagged with how it travels.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    /// An Integer, or the value of an Enumeration item.
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    pub fn carrier(&self) -> Carrier {
        match self {
            Value::Real(_) => Carrier::Real,
            Value::Integer(_) => Carrier::Integer,
            Value::Boolean(_) => Carrier::Boolean,
            Value::String(_) => Carrier::String,
        }
    }
}

/// One row of a model's variable table: everything modelDescription.xml says about a
/// variable, and the key by which the model reads or writes it. Start values are not in the
/// table: they are read from a fresh model, so the XML cannot disagree with the code.
#[derive(Debug, Clone, Copy)]
pub struct Variable<K: 'static> {
    pub vr: u32,
    pub name: &'static str,
    pub ty: Type,
    pub causality: Causality,
    pub variability: Variability,
    pub description: &'static str,
    /// Names of the inputs, parameters and continuous states this output, state derivative or
    /// calculated parameter is computed from. In step and continuous-time mode the inputs and
    /// states among them count (ModelStructure/Outputs and Derivatives); at initialization
    /// the inputs and parameters (ModelStructure/InitialUnknowns).
    pub depends_on: &'static [&'static str],
    pub key: K,
}

impl<K> Variable<K> {
    /// Whether the master may give this variable a value (a start value, an input, a parameter).
    pub const fn is_settable(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
    }
}

/// A unit in UnitDefinitions: SI base-unit exponents and the display units derived from it.
#[derive(Debug, Clone, Copy)]
pub struct Unit {
    pub name: &'static str,
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub base: [i8; 8],
    /// (name, factor): display value = factor * value.
    pub display: &'static [(&'static str, f64)],
}

/// A continuous state of Model Exchange: the state variable and its derivative variable.
#[derive(Debug, Clone, Copy)]
pub struct ContinuousState {
    pub state: &'static str,
    pub derivative: &'static str,
}

/// A model's variables and continuous states, checked when built.
#[derive(Debug, Clone, Copy)]
pub struct Table<K: 'static> {
    pub variables: &'static [Variable<K>],
    /// In the order of the state vector. Empty: no Model Exchange interface.
    pub states: &'static [ContinuousState],
}

const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Position of the variable named `name`, in a const context.
const fn find<K>(variables: &[Variable<K>], name: &str) -> Option<usize> {
    let mut i = 0;
    while i < variables.len() {
        if same(variables[i].name, name) {
            return Some(i);
        }
        i += 1;
    }
    None
}

impl<K: 'static> Table<K> {
    /// The table of `variables` with the continuous `states`. Panics (at compile time, when
    /// used for a `static`) with the rule a row breaks.
    pub const fn new(variables: &'static [Variable<K>], states: &'static [ContinuousState]) -> Self {
        let mut i = 0;
        while i < variables.len() {
            let v = &variables[i];
            let mut j = i + 1;
            while j < variables.len() {
                if variables[j].vr == v.vr {
                    panic!("two variables share a value reference");
                }
                if same(variables[j].name, v.name) {
                    panic!("two variables share a name");
                }
                j += 1;
            }
            let mut d = 0;
            while d < v.depends_on.len() {
                match find(variables, v.depends_on[d]) {
                    None => panic!("a depends_on list names a variable that is not in the table"),
                    Some(k) => {
                        if matches!(
                            variables[k].causality,
                            Causality::Output | Causality::CalculatedParameter | Causality::Local
                        ) && !is_state(states, variables[k].name)
                        {
                            panic!(
                                "a depends_on list names an output or calculated value that is not a continuous state"
                            );
                        }
                    }
                }
                d += 1;
            }
            if matches!(v.variability, Variability::Continuous) && !matches!(v.ty, Type::Real { .. }) {
                panic!("only a Real variable can be continuous");
            }
            if let Type::Enumeration(e) = v.ty {
                if e.items.is_empty() {
                    panic!("an enumeration has no items");
                }
            }
            i += 1;
        }
        let mut s = 0;
        while s < states.len() {
            match (find(variables, states[s].state), find(variables, states[s].derivative)) {
                (Some(x), Some(dx)) => {
                    if !matches!(variables[x].ty, Type::Real { .. }) || !matches!(variables[dx].ty, Type::Real { .. }) {
                        panic!("a continuous state and its derivative are Reals");
                    }
                    if !matches!(variables[dx].causality, Causality::Local | Causality::Output) {
                        panic!("a state derivative is a local or an output");
                    }
                }
                _ => panic!("a continuous state or its derivative is not in the table"),
            }
            s += 1;
        }
        Table { variables, states }
    }

    /// The position of the variable named `name`.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    pub fn is_state(&self, name: &str) -> bool {
        is_state(self.states, name)
    }

    pub fn is_derivative(&self, name: &str) -> bool {
        self.states.iter().any(|s| s.derivative == name)
    }

    /// The enumeration types the variables use, each once, in order of first use.
    pub fn enumerations(&self) -> Vec<&'static Enumeration> {
        let mut out: Vec<&'static Enumeration> = Vec::new();
        for v in self.variables {
            if let Type::Enumeration(e) = v.ty {
                if !out.iter().any(|o| o.name == e.name) {
                    out.push(e);
                }
            }
        }
        out
    }
}

const fn is_state(states: &[ContinuousState], name: &str) -> bool {
    let mut s = 0;
    while s < states.len() {
        if same(states[s].state, name) {
            return true;
        }
        s += 1;
    }
    false
}

/// Refuses an Integer outside its declared bounds and an Enumeration value that is none of
/// its items: rules the table states, so the boundary enforces them for every model.
pub fn check_range<K>(v: &Variable<K>, value: &Value) -> FmuResult {
    match (&v.ty, value) {
        (Type::Integer { min, max }, Value::Integer(i))
            if min.is_some_and(|m| *i < m) || max.is_some_and(|m| *i > m) =>
        {
            let bound = |b: Option<i32>| b.map_or("-".to_owned(), |b| b.to_string());
            Err(format!("{i} is outside {}..{}; {} keeps its value", bound(*min), bound(*max), v.name).into())
        }
        (Type::Enumeration(e), Value::Integer(i)) if e.item(*i).is_none() => {
            let items: Vec<String> = e.items.iter().map(|it| format!("{} ({})", it.name, it.value)).collect();
            Err(format!("{i} is not an item of {}: {}; {} keeps its value", e.name, items.join(", "), v.name).into())
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const fn row(
        vr: u32,
        name: &'static str,
        causality: Causality,
        depends_on: &'static [&'static str],
    ) -> Variable<()> {
        Variable {
            vr,
            name,
            ty: Type::real("m", None),
            causality,
            variability: Variability::Continuous,
            description: "",
            depends_on,
            key: (),
        }
    }

    static GOOD: [Variable<()>; 3] = [
        row(1, "u", Causality::Input, &[]),
        row(2, "x", Causality::Output, &["u", "x"]),
        row(3, "der(x)", Causality::Local, &["u"]),
    ];
    static STATES: [ContinuousState; 1] = [ContinuousState { state: "x", derivative: "der(x)" }];
    static TABLE: Table<()> = Table::new(&GOOD, &STATES);

    #[test]
    fn a_good_table_is_built_at_compile_time_and_answers_lookups() {
        assert_eq!(TABLE.position("der(x)"), Some(2));
        assert!(TABLE.is_state("x") && !TABLE.is_state("u"));
        assert!(TABLE.is_derivative("der(x)"));
    }

    fn panics(build: impl FnOnce() + std::panic::UnwindSafe) -> String {
        let payload = std::panic::catch_unwind(build).expect_err("the table must be refused");
        payload.downcast_ref::<&str>().map(|s| s.to_string()).unwrap_or_default()
    }

    // The same checks at run time, where a failure can be observed (in a static it is a
    // compile error, which a test cannot show).
    #[test]
    fn broken_tables_are_refused_with_the_rule_they_break() {
        let leak = |v: Vec<Variable<()>>| -> &'static [Variable<()>] { Box::leak(v.into_boxed_slice()) };
        let unknown = leak(vec![row(1, "y", Causality::Output, &["nothing"])]);
        assert!(panics(move || {
            let _ = Table::new(unknown, &[]);
        })
        .contains("not in the table"));
        let twice = leak(vec![row(1, "a", Causality::Input, &[]), row(1, "b", Causality::Input, &[])]);
        assert!(panics(move || {
            let _ = Table::new(twice, &[]);
        })
        .contains("value reference"));
        let names = leak(vec![row(1, "a", Causality::Input, &[]), row(2, "a", Causality::Input, &[])]);
        assert!(panics(move || {
            let _ = Table::new(names, &[]);
        })
        .contains("name"));
        let on_output = leak(vec![row(1, "y", Causality::Output, &[]), row(2, "z", Causality::Output, &["y"])]);
        assert!(panics(move || {
            let _ = Table::new(on_output, &[]);
        })
        .contains("not a continuous state"));
        let missing_state: &'static [ContinuousState] =
            Box::leak(vec![ContinuousState { state: "x", derivative: "der(q)" }].into_boxed_slice());
        assert!(panics(move || {
            let _ = Table::new(&GOOD, missing_state);
        })
        .contains("not in the table"));
    }
}

//! The names of option values: one macro that gives an enum of unit
//! variants its spellings, `as_str` and `FromStr`, so every option reads
//! and prints its values the same way.

/// `named!(What, "value description", Enum { Variant => "name", ... })`:
/// `Enum::NAMES` (every name, in order), `Enum::as_str` and a `FromStr`
/// whose error lists the names.
macro_rules! named {
    ($ty:ident, $what:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every name this option takes, in the order the docs list them.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The name of this value.
            #[allow(dead_code)]
            pub fn as_str(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl std::str::FromStr for $ty {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($name => Ok($ty::$variant),)+
                    _ => Err(format!(
                        "unknown {} '{s}' (expected {})",
                        $what,
                        $crate::names::one_of(Self::NAMES)
                    )),
                }
            }
        }
    };
}

pub(crate) use named;

/// `a`, `a or b`, `a, b or c`.
pub(crate) fn one_of(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => (*one).to_string(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

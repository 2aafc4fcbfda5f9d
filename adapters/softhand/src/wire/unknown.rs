//! `code_enum!`: an on-wire code as an enum that keeps unknown values.

/// Declares `enum $name { $variant = $value, …, Unknown($ty) }` with
/// `From<$ty>` and `From<$name> for $ty`, so a code this crate does not know
/// round-trips instead of failing to parse.
macro_rules! code_enum {
    (
        $(#[$attr:meta])*
        pub enum $name:ident: $ty:ty {
            $( $(#[$vattr:meta])* $variant:ident = $value:expr ),+ $(,)?
        }
    ) => {
        $(#[$attr])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $name {
            $( $(#[$vattr])* $variant, )+
            /// A code this crate does not know, kept as it was on the wire.
            Unknown($ty),
        }

        impl From<$ty> for $name {
            fn from(raw: $ty) -> Self {
                match raw {
                    $( v if v == $value => Self::$variant, )+
                    other => Self::Unknown(other),
                }
            }
        }

        impl From<$name> for $ty {
            fn from(code: $name) -> Self {
                match code {
                    $( $name::$variant => $value, )+
                    $name::Unknown(other) => other,
                }
            }
        }
    };
}

pub(crate) use code_enum;

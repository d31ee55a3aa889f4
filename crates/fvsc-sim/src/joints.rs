//! Run-time joint counts onto const generics: [`MAX_JOINTS`], [`with_const!`](crate::with_const)
//! and [`with_joints!`](crate::with_joints), used by the law factory, [`crate::DynLaw`] and the
//! bindings. A new joint count goes here (and in `with_joints!`'s list).

/// Most joints a [`crate::DynLaw`] (and so the Python layer) supports.
pub const MAX_JOINTS: usize = 9;

/// `with_const!(v, N, [1 2 3] => body, otherwise)`: runs `body` with `const N: usize = v` for
/// each listed value, `otherwise` for any other (run-time sizes onto const generics).
#[macro_export]
macro_rules! with_const {
    ($v:expr, $n:ident, [$($k:literal)*] => $body:expr, $else:expr) => {
        match $v {
            $( $k => {
                const $n: usize = $k;
                $body
            } )*
            _ => $else,
        }
    };
}

/// `with_joints!(dof, N => body, otherwise)` for `dof` in `1..=MAX_JOINTS`.
#[macro_export]
macro_rules! with_joints {
    ($v:expr, $n:ident => $body:expr, $else:expr) => {
        $crate::with_const!($v, $n, [1 2 3 4 5 6 7 8 9] => $body, $else)
    };
}

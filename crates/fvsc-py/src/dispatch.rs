//! From run-time sizes to the const generics of puma-dyn's and fvsc-core's types.

/// `with_const!(v, N, [1 2 3] => body, otherwise)`: runs `body` with `const N: usize = v` for
/// each listed value, `otherwise` for any other.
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
pub(crate) use with_const;

/// Joint counts the Python controllers and simulator support.
pub const MAX_JOINTS: usize = 9;

/// `with_joints!(n, N => body, otherwise)` for `n` in `1..=MAX_JOINTS`.
macro_rules! with_joints {
    ($v:expr, $n:ident => $body:expr, $else:expr) => {
        $crate::dispatch::with_const!($v, $n, [1 2 3 4 5 6 7 8 9] => $body, $else)
    };
}
pub(crate) use with_joints;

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

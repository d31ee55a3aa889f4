"""Hypothesis strategies shared by the Python tests: arrays of every dtype, shape and memory
layout (including non-contiguous views), NaN/inf, empty arrays and non-arrays."""
import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp


def junk(n: int, good_shapes=None):
    """Anything an argument might be, with right-shaped float arrays for ``n`` mixed in."""
    shapes = hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=max(7, n + 1))
    good = good_shapes or [(n,), (4, n), (0, n)]
    return st.one_of(
        hnp.arrays(dtype=st.sampled_from([np.float64, np.float32, np.float16]), shape=shapes,
                   elements=st.floats(allow_nan=True, allow_infinity=True, width=16)),
        hnp.arrays(dtype=np.int64, shape=shapes, elements=st.integers(-5, 5)),
        hnp.arrays(dtype=np.float64, shape=st.sampled_from(good), elements=st.floats(-3, 3)),
        # non-contiguous views of right-shaped data
        hnp.arrays(dtype=np.float64, shape=st.sampled_from([(2 * s[0], *s[1:]) for s in good]),
                   elements=st.floats(-3, 3)).map(lambda a: a[::2]),
        hnp.arrays(dtype=np.float64, shape=st.sampled_from([s[::-1] for s in good if len(s) == 2] or [(n,)]),
                   elements=st.floats(-3, 3)).map(lambda a: a.T),
        st.lists(st.floats(allow_nan=True), max_size=8),
        st.just("text"),
        st.just(None),
        hnp.arrays(dtype=np.complex128, shape=(n,)),
        hnp.arrays(dtype=np.bool_, shape=(n,)),
    )

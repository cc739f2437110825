"""Random arrays, shapes and dtypes into every Model method: ValueError or finite results."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import fopid
from conftest import PLANAR

ROBOT = fopid.Model(PLANAR)

dtypes = st.one_of(
    hnp.floating_dtypes(),
    hnp.integer_dtypes(),
    hnp.unsigned_integer_dtypes(),
    hnp.boolean_dtypes(),
    hnp.complex_number_dtypes(),
    hnp.unicode_string_dtypes(max_len=3),
    hnp.datetime64_dtypes(),
)
shaped = hnp.arrays(dtype=dtypes, shape=hnp.array_shapes(min_dims=0, max_dims=3, max_side=4))
# The right shape and dtype more often, with any float (huge, tiny, nan, inf).
right = hnp.arrays(dtype=np.float64, shape=2)
lists = st.lists(st.one_of(st.floats(), st.integers(), st.text(max_size=2), st.none()), max_size=4)
arrays = st.one_of(shaped, right, right, lists, st.floats(), st.none(), st.text(max_size=3))

METHODS = {
    "mass_matrix": 1,
    "bias": 2,
    "gravity": 1,
    "coriolis_matrix": 2,
    "inverse_dynamics": 3,
}


@settings(max_examples=400, deadline=None, database=None)  # no .hypothesis/ folder
@given(method=st.sampled_from(sorted(METHODS)), data=st.data())
def test_methods_refuse_or_return_finite(method, data):
    args = [data.draw(arrays) for _ in range(METHODS[method])]
    try:
        out = getattr(ROBOT, method)(*args)
    except ValueError:
        return
    assert isinstance(out, np.ndarray) and out.dtype == np.float64
    assert out.shape in ((2,), (2, 2))
    assert np.all(np.isfinite(out))

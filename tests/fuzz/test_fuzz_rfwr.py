"""Fuzzing pmrl.RFWR: construction, add_rf/add_grid, predict (one and batch), gradient,
predict_with_gradient, update, from_bytes."""

from __future__ import annotations

import numpy as np
from fuzz_support import arrays_like, check_call, finite_floats, junk
from hypothesis import given
from hypothesis import strategies as st

import pmrl


@given(
    n_in=st.one_of(st.integers(-3, 20), junk),
    n_out=st.one_of(st.integers(-3, 20), junk),
    metric=st.one_of(arrays_like(2), st.lists(arrays_like(2), max_size=3)),
    keywords=st.dictionaries(
        st.sampled_from(["forgetting", "a_min", "p0", "update_cutoff"]),
        st.one_of(finite_floats, junk),
        max_size=2,
    ),
)
def test_construction_raises_only_value_or_type_error(n_in, n_out, metric, keywords):
    check_call(lambda: pmrl.RFWR(n_in, n_out, metric, **keywords))


@given(data=st.data())
def test_calls_on_a_model_keep_it_finite_and_unchanged_when_rejected(data):
    forgetting = data.draw(st.sampled_from([1.0, 0.999, 0.5]))
    model = pmrl.RFWR(2, 2, [2500.0, 90.0], forgetting=forgetting)
    model.add_grid([-0.2, -1.0], [0.2, 1.0], [4, 4])
    operations = ["predict", "gradient", "predict_with_gradient", "update", "add_rf",
                  "add_grid", "predict_many", "from_bytes"]
    for _ in range(data.draw(st.integers(1, 12))):
        op = data.draw(st.sampled_from(operations))
        x = data.draw(arrays_like(2))
        state = model.to_bytes
        if op == "update":
            y = data.draw(arrays_like(2))
            check_call(lambda x=x, y=y: model.update(x, y), state)
        elif op == "add_rf":
            check_call(lambda x=x: model.add_rf(x), state)
        elif op == "add_grid":
            high = data.draw(arrays_like(2))
            counts = data.draw(st.one_of(arrays_like(2), st.lists(st.integers(-2, 5), max_size=3)))
            check_call(lambda x=x, high=high, counts=counts: model.add_grid(x, high, counts), state)
        elif op == "predict_many":
            rows = data.draw(st.lists(arrays_like(2), max_size=40))
            check_call(lambda rows=rows: model.predict(rows), state)
        elif op == "from_bytes":
            blob = bytearray(model.to_bytes())
            for _ in range(data.draw(st.integers(0, 3))):
                where = data.draw(st.integers(0, len(blob) - 1))
                blob[where] = data.draw(st.integers(0, 255))
            cut = data.draw(st.integers(0, len(blob)))
            ok, loaded = check_call(lambda blob=bytes(blob[:cut]): pmrl.RFWR.from_bytes(blob))
            if ok:
                assert np.all(np.isfinite(loaded.predict([0.0, 0.0])))
        else:
            check_call(lambda x=x, op=op: getattr(model, op)(x), state)
    assert pmrl.RFWR.from_bytes(model.to_bytes()).n_rf == model.n_rf

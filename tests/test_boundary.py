"""The Python/native boundary: a scenario resolved once and reused gives the same results as
resolving its JSON text at every call (the same core computation, so bit for bit), survives
pickling, and a wrong type is a ValueError naming what is accepted."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import sailform
from sailform import _native


def _short() -> sailform.Scenario:
    return sailform.paper_scenario().replace(duration_periods=2.0, strategies=["kept"])


def test_a_resolved_scenario_gives_the_results_of_its_text() -> None:
    s = _short()
    handle = s.resolved()
    assert s.resolved() is handle  # made once, then kept
    assert handle.name == s.name
    assert handle.period == pytest.approx(s.resolve()["period"], rel=0, abs=0)
    by_text, arrays_text = _native.simulate(s.to_json(), True, None)
    by_handle, arrays_handle = _native.simulate(handle, True, None)
    assert len(arrays_text) == len(arrays_handle) == 1
    np.testing.assert_array_equal(arrays_text[0], arrays_handle[0])
    assert by_text["formation"] == by_handle["formation"]
    assert by_text["runs"][0]["metrics"] == by_handle["runs"][0]["metrics"]
    # The public entry point, twice on the same scenario: the same run both times.
    a = sailform.simulate(s).runs["kept"]
    b = sailform.simulate(s).runs["kept"]
    np.testing.assert_array_equal(a.data, arrays_text[0])
    np.testing.assert_array_equal(a.data, b.data)
    np.testing.assert_array_equal(
        a.metrics.equal_time.node_positions, b.metrics.equal_time.node_positions
    )


def test_a_scenario_with_its_resolved_form_pickles() -> None:
    s = _short()
    s.resolved()
    t = pickle.loads(pickle.dumps(s))
    assert t == s
    assert "_resolved" not in t.__dict__
    np.testing.assert_array_equal(
        sailform.simulate(t).runs["kept"].data, sailform.simulate(s).runs["kept"].data
    )


def test_simulate_refuses_what_is_neither_text_nor_resolved() -> None:
    with pytest.raises(ValueError, match="JSON text or a ResolvedScenario"):
        _native.simulate(42, True, None)  # type: ignore[arg-type]

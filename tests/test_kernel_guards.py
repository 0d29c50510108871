"""The kernel's measured speed tricks (docs/performance.md), guarded by what the compiler
made of them: a change that undoes one fails here, not only in a benchmark.

The kernel is compiled afresh in a subprocess (empty NUMBA_CACHE_DIR) and its LLVM IR read
by tests/support/kernel_ir.py; the fixture ``ir`` (tests/conftest.py) starts it when the suite is
collected, so that it compiles on the second core while the other tests run. Checked by
mutation when written: passing a view inside the march loop puts refcount calls into its
loop blocks; a float counter in cfl_row removes its vector integer adds and most of its
vector arithmetic.
"""

import pytest


@pytest.mark.parametrize(
    "layout",
    ["march_block", "round_march_block", "nodes_march_block", "round_nodes_march_block"],
)
def test_the_march_loop_holds_no_reference_counting(ir, layout):
    """Every compiled march: the plane slot and the round bin, realizations innermost and
    nodes innermost."""
    # the loop analysis sees the march's loops and the refcounting of set-up and exit
    assert ir[f"{layout}_loop_blocks"] > 20
    assert ir[f"{layout}_refcounts_outside_loops"] > 0
    assert ir[f"{layout}_refcounts_in_loops"] == 0


@pytest.mark.parametrize(
    "loop",
    ["slopes", "jacobian", "predict_coef", "flux", "friction", "correct", "cap_apply",
     "predict_coef_round", "predict_cons_round", "correct_c_round", "correct_b_round"],
)  # fmt: skip
def test_every_node_loop_of_the_few_realization_layout_vectorizes(ir, loop):
    """kernel_nodes.py exists to make the loops over a level's nodes vector loops; its
    corrector count is an integer for the same reason as the row counts."""
    assert ir[f"nodes_{loop}"]["vector_double_ops"] > 0
    if loop == "correct":
        assert ir[f"nodes_{loop}"]["vector_integer_adds"] > 0


@pytest.mark.parametrize("row", ["cfl_row", "corr_b_row", "cap_row"])
def test_loops_gated_by_a_count_count_in_vector_integers(ir, row):
    assert ir[row]["vector_integer_adds"] > 0


@pytest.mark.parametrize(
    "row",
    ["cfl_row", "corr_b_row", "cap_row", "slope2_row", "corr_c_coef_row", "pred_coef_row",
     "friction_row", "flux_row"],
)  # fmt: skip
def test_every_row_loop_vectorizes(ir, row):
    assert ir[row]["vector_double_ops"] > 0


@pytest.mark.parametrize(
    "row",
    [
        "pred_coef_round_row",
        "pred_cons_round_row",
        "corr_round_row",
        "edge_c_round_row",
        "edge_b_round_row",
    ],
)
def test_every_round_bin_row_vectorizes(ir, row):
    assert ir[row]["vector_double_ops"] > 0


@pytest.mark.parametrize(
    "loop", ["normals64", "read64", "advance_rows", "bridge", "normals32", "read32"]
)
def test_the_field_loops_vectorize_their_polynomials_and_call_no_libm(ir, loop):
    """The correlated fields' normals and Phi (pipeline.equilibrium.fields) are polynomials
    with explicit FMAs so that they vectorize over realizations: a libm log, exp or sin in
    these loops would be a scalar call per realization (docs/fields.md)."""
    assert ir[loop]["vector_fma"] > 0
    assert ir[loop]["libm_calls"] == 0


@pytest.mark.parametrize("loop", ["normals32", "read32"])
def test_the_float32_field_loops_run_eight_lanes(ir, loop):
    """The float32 normals and Phi pay only if their loops are all float32: a float64
    value in them (the uniforms, the state G) would keep the loop at four lanes."""
    assert ir[loop]["eight_float_lanes"] > 0


@pytest.mark.parametrize(
    "loop",
    ["cfl_row", "corr_b_row", "slope2_row", "corr_c_coef_row", "pred_coef_row",
     "friction_row", "flux_row", "nodes_slopes", "nodes_jacobian", "nodes_predict_coef",
     "nodes_flux", "nodes_friction", "nodes_correct"],
)  # fmt: skip
def test_float32_loops_compute_in_float32(ir, loop):
    """grid.precision = float32 doubles the vector width only if no constant or scalar
    promotes a loop to double (pipeline.precision.lit). The return-map loops are left
    out: they count into float64 counters (caps, the non-finite flag) by design."""
    facts = ir[f"float32{loop}"]
    assert facts["vector_float_ops"] > 0
    assert facts["double_ops_in_loops"] == 0

"""Facts about the compiled kernel's LLVM IR, printed as JSON (run in a fresh process with an
empty NUMBA_CACHE_DIR by tests/test_kernel_guards.py, so that every function is compiled
here and its IR can be read)."""

import dataclasses
import functools
import json
import re

import numpy as np

from pipeline.equilibrium import fields, kernel, kernel_nodes, rows, rows_round
from pipeline.equilibrium.problem import build_problem
from pipeline.equilibrium.solver import march

ROWS = (
    "cfl_row",
    "corr_b_row",
    "cap_row",
    "slope2_row",
    "corr_c_coef_row",
    "pred_coef_row",
    "friction_row",
    "flux_row",
)
ROUND_ROWS = (
    "pred_coef_round_row",
    "pred_cons_round_row",
    "corr_round_row",
    "edge_c_round_row",
    "edge_b_round_row",
)


FIELD_LOOPS = ("normals64", "read64", "advance_rows", "bridge")
FIELD_LOOPS32 = ("normals32", "read32")
NODE_LOOPS = (
    "slopes",
    "jacobian",
    "predict_coef",
    "flux",
    "friction",
    "correct",
    "predict_coef_round",
    "predict_cons_round",
    "correct_c_round",
    "correct_b_round",
    "cap_apply",
)


@functools.cache
def _defined(sig) -> list[str]:
    """The function definitions of the march compiled for ``sig``, read once."""
    return re.split(r"\n(?=define )", kernel.march_block.inspect_llvm(sig))


def body(
    name: str,
    module=rows,
    precision: str = "float64",
    geometry: str | None = None,
    layout: str | None = "rows",
) -> str:
    """The IR of the function ``name`` of ``module`` itself (not its callees, not a
    wrapper) as it is linked into a compiled march (kernel.march_block) of arrays of
    ``precision``, of the
    layout ``layout`` (its ``by_nodes`` None or kernel_nodes.NODES), if given, and of the
    geometry (its ``geo`` None or a kernel.Round). The inner functions (pipeline.inner)
    exist only there: this is the code that runs."""
    f = kernel.march_block

    def fits(sig) -> bool:
        if not any(f"array({precision}" in str(a) for a in sig):
            return False
        plane, rows_layout = str(sig[3]) == "none", str(sig[5]) == "none"
        if geometry is not None and plane != (geometry == "plane"):
            return False
        return layout is None or rows_layout == (layout == "rows")

    mod = module.__name__.rsplit(".", 1)[-1]
    pat = re.compile(rf"@_ZN\w*?{len(mod)}{mod}{len(name)}{name}\w*\(")
    for sig in (s for s in f.signatures if fits(s)):
        found = [
            fn
            for fn in _defined(sig)
            if fn.startswith("define")
            and pat.search(fn.split("\n", 1)[0])
            and "cpython" not in fn.split("\n", 1)[0]
        ]
        if found:
            return "\n".join(found)
    raise LookupError(f"no march of {precision}, {geometry}, {layout} defines {name}")


def blocks(ir: str) -> dict[str, tuple[str, list[str]]]:
    """Basic blocks: label -> (text, successor labels)."""
    out, label, lines = {}, "entry", []
    for line in ir.split("\n")[1:]:
        m = re.match(r"^([\w.]+):", line)
        if m:
            out[label] = "\n".join(lines)
            label, lines = m.group(1), []
        else:
            lines.append(line)
    out[label] = "\n".join(lines)
    return {k: (v, re.findall(r"label %([\w.]+)", v)) for k, v in out.items()}


def loop_blocks(bl: dict) -> set[str]:
    """Blocks on a cycle of the control-flow graph (Tarjan's strongly connected components)."""
    index, low, stack, on, found, counter = {}, {}, [], set(), set(), [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in bl[v][1]:
            if w not in bl:
                continue
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in bl[v][1]:
                found.update(comp)

    import sys

    sys.setrecursionlimit(100000)
    for v in bl:
        if v not in index:
            strong(v)
    return found


def main() -> None:
    p = build_problem(
        30, 15, wall="coulomb", dx=0.1, depth=0.5, zeta_phi=0.1, zeta_delta=0.1, zeta_rho=0.1
    )
    march(p, range(3), 1, np.array([p.n_half]), np.array([5]), ("sigma_yy",), layout="realizations")
    corr = build_problem(
        30,
        15,
        dx=0.1,
        depth=0.5,
        zeta_phi=0.1,
        zeta_rho=0.1,
        ell_phi=(0.1, 0.1),
        ell_rho=(0.1, 0.1),
    )
    march(
        corr,
        range(3),
        1,
        np.array([corr.n_half]),
        np.array([5]),
        ("sigma_yy",),
        layout="realizations",
    )
    march(p, range(3), 1, np.array([p.n_half]), np.array([5]), ("sigma_yy",), layout="nodes")
    # the round bin, both couplings (its predictor rows differ between them)
    for coupling in ("coefficient", "conservative"):
        rp = build_problem(
            30, 15, wall="coulomb", dx=0.1, depth=0.5, zeta_phi=0.1, zeta_delta=0.1,
            zeta_rho=0.1, geometry="axisymmetric", coupling=coupling,
        )  # fmt: skip
        for layout in ("realizations", "nodes"):
            march(rp, range(3), 1, np.array([rp.n_half]), np.array([5]), ("sigma_yy",),
                  layout=layout)  # fmt: skip
    p32 = dataclasses.replace(p, precision="float32")
    for layout in ("realizations", "nodes"):
        march(p32, range(3), 1, np.array([p.n_half]), np.array([5]), ("sigma_yy",), layout=layout)
    corr32 = dataclasses.replace(corr, precision="float32")
    march(corr32, range(3), 1, np.array([corr.n_half]), np.array([5]), ("sigma_yy",))
    refcount = re.compile(r"call \w* ?void @NRT_(incref|decref)")
    facts = {}
    marches = (
        ("march_block", "plane", "rows"),
        ("round_march_block", "round", "rows"),
        ("nodes_march_block", "plane", "nodes"),
        ("round_nodes_march_block", "round", "nodes"),
    )
    for key, geometry, layout in marches:
        bl = blocks(body("march_block", kernel, geometry=geometry, layout=layout))
        loops = loop_blocks(bl)
        facts[f"{key}_blocks"] = len(bl)
        facts[f"{key}_loop_blocks"] = len(loops)
        facts[f"{key}_refcounts_in_loops"] = sum(len(refcount.findall(bl[b][0])) for b in loops)
        facts[f"{key}_refcounts_outside_loops"] = sum(
            len(refcount.findall(t)) for b, (t, _) in bl.items() if b not in loops
        )
    for name in NODE_LOOPS:
        ir = body(name, kernel_nodes, layout="nodes")
        facts[f"nodes_{name}"] = {
            "vector_double_ops": len(re.findall(r"<\d+ x double>", ir)),
            "vector_integer_adds": len(re.findall(r"add <\d+ x i64>", ir)),
        }
    for name in ROUND_ROWS:
        ir = body(name, rows_round, geometry="round")
        facts[name] = {"vector_double_ops": len(re.findall(r"<\d+ x double>", ir))}
    for name in ROWS:
        ir = body(name)
        facts[name] = {
            "vector_double_ops": len(re.findall(r"<\d+ x double>", ir)),
            "vector_integer_adds": len(re.findall(r"add <\d+ x i64>", ir)),
        }
    # float32 specializations: double arithmetic inside their loops would mean a constant
    # or scalar that promotes (pipeline.precision)
    double = re.compile(r"= (?:fadd|fsub|fmul|fdiv|fpext|fcmp \w+)[^\n]*double")
    plane_loops = tuple(n for n in NODE_LOOPS if not n.endswith("_round"))
    for module, names, prefix, layout in (
        (rows, ROWS, "", "rows"),
        (kernel_nodes, plane_loops, "nodes_", "nodes"),
    ):
        for name in names:
            bl = blocks(body(name, module, "float32", layout=layout))
            loops = loop_blocks(bl)
            facts[f"float32{prefix}{name}"] = {
                "vector_float_ops": sum(len(re.findall(r"<\d+ x float>", bl[b][0])) for b in loops),
                "double_ops_in_loops": sum(len(double.findall(bl[b][0])) for b in loops),
            }
    # libm as a plain call (erf) or as the LLVM intrinsic numba emits (llvm.log.f64)
    libm = re.compile(r"call [^@]*@(?:llvm\.)?(log|exp|sin|cos|sincos|erf|erfc|pow)(?:\.\w+)?\(")
    for name in FIELD_LOOPS:
        ir = body(name, fields, layout=None)
        facts[name] = {
            "vector_fma": len(re.findall(r"@llvm\.fma\.v\d+f64", ir)),
            "libm_calls": len(libm.findall(ir)),
        }
    for name in FIELD_LOOPS32:
        ir = body(name, fields, "float32", layout=None)
        facts[name] = {
            "vector_fma": len(re.findall(r"@llvm\.fma\.v\d+f32", ir)),
            "eight_float_lanes": len(re.findall(r"<(?:8|16) x float>", ir)),
            "libm_calls": len(libm.findall(ir)),
        }
    print(json.dumps(facts))


if __name__ == "__main__":
    main()

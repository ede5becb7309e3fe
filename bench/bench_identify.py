"""Identification figures, each beside its baseline measured in the same run.

    python bench/bench_identify.py [--runs 100] [--rows 1000000] [--baseline CHECKOUT] [--only 2,3,4,5,6]

1. regressor and identify of 7-axis URDF arms (baxter's left arm and talos' left arm,
   arm_left_1..7 of talos_reduced.urdf, from example-robot-data, a sub-chain written as a spec): this tree (the numeric route;
   ``identify`` of 2,000 samples) beside the checkout given as --baseline (before the
   numeric route: the symbolic one), capped at 60 s, CPU time of each child process; and
   the whole baxter URDF (a 17-joint tree) the same way.
2. The Panda's physically consistent fit (70 inertial parameters plus friction: the
   spec's), the SDP alone, beside the weighted least-squares fit of the same data.
3. 1,000,000 samples of the Panda read and stacked (``identify``, a child process):
   wall and CPU time and peak memory (ru_maxrss), beside the previous reader (csv module,
   whole file in memory, one lstsq) on the same file through a checkout given as
   --baseline (skipped without it).
4. --runs seeded runs on the PUMA 560 and the Panda with Pinocchio-simulated torques
   (tests/test_identify_physical.py's Setup): how often the physical fit is physical
   (every pseudo-inertia PSD to 1e-9), its torque RMS within 5 % of OLS, its base
   parameters within 3 sigma of the truth; the suite runs 8 of them.
5. The stacking alone, in process, on 200,000 rows of figure 3's file: the Householder QR
   route per chunk with numpy's default BLAS threads (the route before the Gram route)
   beside the Gram route on one BLAS thread, and the largest relative difference of their
   weighted least-squares estimates.
6. irls and iv on the PUMA 560 and the Panda (figure 4's data, one seed, sigma 0 and
   0.05): seconds, passes, the largest error relative to the truth (sigma 0) and the
   largest |error| / std (sigma 0.05), beside ols.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
PYTHON = sys.executable


def child(args, env_path=ROOT, timeout=60.0):
    """(cpu seconds, wall seconds, peak MB, returncode) of ``python -m robotspec ARGS`` with ``env_path`` first."""
    env = dict(os.environ, PYTHONPATH=str(env_path))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    try:
        done = subprocess.run([PYTHON, "-m", "robotspec", *map(str, args)], env=env, capture_output=True,
                              timeout=timeout, cwd=env_path)  # -m puts the cwd first on sys.path
        code = done.returncode
    except subprocess.TimeoutExpired:
        return math.inf, timeout, math.nan, "timeout"
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return cpu, wall, after.ru_maxrss / 1024, code


def arm_spec(urdf: Path, prefix: str, out: Path, name: str) -> Path | None:
    """The links of ``urdf`` whose names start with ``prefix`` as a spec (a 7-axis sub-chain)."""
    import yaml
    from robotspec.spec.urdf_reader import read_urdf_file
    from robotspec.spec.urdf_document import spec_document
    try:
        document = yaml.safe_load(spec_document(read_urdf_file(urdf)).text)
    except Exception as exc:  # noqa: BLE001 - a figure, not a test: say why and go on
        print(f"  {urdf.name}: not read ({exc})")
        return None
    links = [link for link in document["links"] if link["name"].startswith(prefix) and
             ("value" in link or "variable" in link)]  # a general joint's value, or a joint's own variable
    links[0]["parent"] = "base"
    document.update(name=name, links=links)
    document.pop("coordinates", None)
    if all("value" in link for link in links):
        document["coordinates"] = [link["value"] for link in links]
    document.pop("end_effector", None)
    out.write_text(yaml.safe_dump(document, sort_keys=False))
    return out


def excite(spec: Path, out: Path, samples: int):
    subprocess.run([PYTHON, "-m", "robotspec", "excite", spec, "-o", out, "--simulate", "--noise", "0.01",
                    "--samples", str(samples), "--iterations", "0", "--numeric"],
                   env=dict(os.environ, PYTHONPATH=str(ROOT)), check=True, capture_output=True)


def arms(tmp: Path, baseline: Path | None) -> None:
    print("1. regressor / identify of 7-axis URDF arms: this tree beside the baseline (CPU s, cap 60 s)")
    share = Path(sys.prefix) / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / \
        "site-packages" / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
    cases = [(share / "baxter_description" / "urdf" / "baxter.urdf", "left_", "baxter-left-arm"),
             (share / "talos_data" / "robots" / "talos_reduced.urdf", "arm_left_", "talos-left-arm")]
    cases.append((cases[0][0], None, "baxter (the whole URDF: a 17-joint tree)"))
    for urdf, prefix, name in cases:
        spec = urdf if prefix is None else arm_spec(urdf, prefix, tmp / f"{name}.yaml", name)
        if spec is None:
            continue
        data = tmp / f"{name.split()[0]}.csv"
        excite(spec, data, 2000)
        for label, path in (("this tree", ROOT), ("baseline", baseline)):
            if path is None:
                continue
            figures = []
            for args in (["regressor", spec], ["identify", spec, data]):
                cpu, wall, _, code = child(args, env_path=path)
                figures.append("> 60 s (stopped)" if code == "timeout" else
                               f"{cpu:.2f} s CPU ({wall:.2f} s wall)" + ("" if code == 0 else f", exit {code}"))
            print(f"  {name}, {label}: regressor {figures[0]}; identify of 2,000 samples {figures[1]}")


def panda_sdp() -> None:
    print("2. the Panda's physically consistent fit beside weighted least squares (same data, in process, best of 3)")
    from test_identify_physical import Setup
    from robotspec.identify import methods
    setup = Setup("panda", samples=400)
    acc = setup.accumulator(0.05, 1)
    for method in ("wls", "physical"):
        times = []
        for _ in range(3):
            start = time.perf_counter()
            found = methods.fit(setup.result, acc, setup.values, method)
            times.append(time.perf_counter() - start)
        print(f"  {method}: {min(times):.3f} s (p = {len(setup.result.standard)}, b = {len(setup.result.base)}; "
              f"physical: {found.physical})")


def write_rows(path: Path, spec, rows: int, seed: int = 0) -> None:
    from test_identify_physical import Setup  # noqa: F401 - tests/ on the path
    rng = np.random.default_rng(seed)
    n = spec.n
    names = spec.coordinate_names
    header = [*names, *(f"{c}_dot" for c in names), *(f"{c}_ddot" for c in names), *(f"tau_{c}" for c in names)]
    with open(path, "w") as handle:
        handle.write(",".join(header) + "\n")
        block = 100_000
        for start in range(0, rows, block):
            count = min(block, rows - start)
            data = np.hstack([rng.uniform(-2, 2, (count, n)), rng.uniform(-1, 1, (count, 3 * n))])
            np.savetxt(handle, data, delimiter=",", fmt="%.9g")


def million(tmp: Path, rows: int, baseline: Path | None) -> None:
    print(f"3. {rows:,} samples of the Panda: identify (child process)")
    from robotspec.spec.loader import load_spec
    spec_path = ROOT / "specs" / "panda.yaml"
    data = tmp / "panda-rows.csv"
    write_rows(data, load_spec(str(spec_path)), rows)
    print(f"  file: {data.stat().st_size / 1e6:.0f} MB")
    cpu, wall, peak, code = child(["identify", spec_path, data], timeout=900)
    print(f"  this tree: {wall:.1f} s wall, {cpu:.1f} s CPU, peak {peak:.0f} MB (exit {code})")
    if baseline is not None:
        cpu, wall, peak, code = child(["identify", spec_path, data], env_path=baseline, timeout=900)
        print(f"  baseline {baseline}: {wall:.1f} s wall, {cpu:.1f} s CPU, peak {peak:.0f} MB (exit {code})")


def routes(tmp: Path, rows: int) -> None:
    print(f"5. stacking {rows:,} rows of the Panda in process: QR route (default BLAS threads) beside the Gram route")
    from robotspec.identify.blas import single_thread
    from robotspec.identify.data import read_chunks
    from robotspec.identify.fit import Accumulator, least_squares
    from robotspec.identify.identification import regression
    from robotspec.spec.configuration import substitution
    from robotspec.spec.loader import load_spec
    spec = load_spec(str(ROOT / "specs" / "panda.yaml"))
    values = substitution(spec, {}, numeric=True)
    result = regression(spec, values, numeric=True)
    data = tmp / "panda-route.csv"
    write_rows(data, spec, rows)
    kernel = result.kernel(values, ("Yb",))
    chunks = [(kernel(c.rows())["Yb"], c.tau) for c in read_chunks(str(data), spec)]
    names = [p.name for p in result.base.parameters]
    estimates = {}
    for label, route, threads in (("QR, default threads", "qr", False), ("Gram, one thread", "gram", True)):
        start = time.process_time()
        with single_thread() if threads else contextlib.nullcontext():
            acc = Accumulator(spec.n, len(result.base), route)
            for Yb, tau in chunks:
                acc.add(Yb, tau) if threads else _add_threaded(acc, Yb, tau)
            estimates[label] = least_squares(names, acc).estimate
        print(f"  {label}: {time.process_time() - start:.2f} s CPU (precise: {acc.precise()})")
    a, b = estimates.values()
    print(f"  largest relative difference of the estimates: {np.max(np.abs(a - b)) / np.max(np.abs(a)):.1e}")


def _add_threaded(acc, Yb, tau):
    """Accumulator.add's QR update with numpy's default BLAS threads (the route before this change)."""
    if acc.scale is None:
        top = float(np.max(np.abs(tau)))
        acc.scale = 2.0 ** math.frexp(top)[1] if top > 0 else 1.0
    acc.largest = max(acc.largest, float(np.max(np.abs(tau))))
    for j in range(acc.n):
        rows = np.column_stack([Yb[:, j, :], tau[:, j] / acc.scale])
        R = np.linalg.qr(np.vstack([acc.R[j], rows]), mode="r")
        acc.R[j][:len(R)] = R
        acc.R[j][len(R):] = 0.0
    acc.count += len(tau)


def iterative() -> None:
    print("6. irls and iv beside ols (one seed; Pinocchio-simulated torques, time column t)")
    from test_identify_physical import Setup
    from robotspec.identify import methods
    from robotspec.identify.fit import Declined
    for name in ("puma560", "panda"):
        setup = Setup(name)
        for sigma in (0.0, 0.05):
            acc, data = setup.accumulator(sigma, 1), setup.passes(sigma, 1)
            cells = []
            for method in ("ols", "irls", "iv"):
                start = time.perf_counter()
                try:
                    found = methods.fit(setup.result, acc, setup.values, method, data=data)
                except Declined as reason:
                    cells.append(f"{method} declined after {time.perf_counter() - start:.2f} s ({reason})")
                    continue
                elapsed = time.perf_counter() - start
                error = np.abs(found.fit.estimate - setup.truth)
                figure = (f"error {np.max(error) / np.max(np.abs(setup.truth)):.1e}" if sigma == 0 else
                          f"max |error|/std {np.max(error / found.fit.std):.2f}")
                cells.append(f"{method} {elapsed:.2f} s, {found.iterations or 0} passes, {figure}")
            print(f"  {name}, sigma {sigma}: " + "; ".join(cells))


def seeded(runs: int) -> None:
    print(f"4. {runs} seeded runs, sigma 0.05, Pinocchio-simulated torques")
    from test_identify_physical import Setup, _definitions, _links
    from robotspec.identify import methods
    from robotspec.identify.physical import pseudo_inertia
    for name in ("puma560", "panda"):
        setup = Setup(name)
        physical = within = inside = pairs = 0
        start = time.perf_counter()
        for seed in range(runs):
            acc = setup.accumulator(0.05, seed)
            ols = methods.fit(setup.result, acc, setup.values, "ols")
            found = methods.fit(setup.result, acc, setup.values, "physical")
            physical += all(np.linalg.eigvalsh(pseudo_inertia(found.beta[i]))[0] >= -1e-9
                            for i in _links(setup.result).values())
            within += np.sqrt(np.mean(found.fit.residual_rms ** 2)) <= 1.05 * np.sqrt(np.mean(ols.fit.residual_rms ** 2))
            near = np.abs(found.fit.estimate - setup.truth) <= 3 * ols.fit.std + 1e-12
            inside += bool(np.all(near))
            pairs += int(np.sum(near))
            assert np.allclose(_definitions(setup) @ found.beta, found.fit.estimate, rtol=1e-12, atol=1e-12)
        elapsed = time.perf_counter() - start
        total = runs * len(setup.truth)
        print(f"  {name}: physical {physical}/{runs}, RMS within 5 % of OLS {within}/{runs}, base parameters "
              f"within 3 sigma of the truth: {pairs}/{total} ({100 * pairs / total:.1f} %), all at once in "
              f"{inside}/{runs} runs; {elapsed:.1f} s ({elapsed / runs:.2f} s a run)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--baseline", type=Path, default=None, help="an earlier checkout for figures 1 and 3")
    parser.add_argument("--only", default="1,2,3,4,5,6", help="the figures to measure, e.g. 3,5")
    args = parser.parse_args()
    only = {int(k) for k in args.only.split(",")}
    with tempfile.TemporaryDirectory() as tmp:
        figures = {1: lambda: arms(Path(tmp), args.baseline), 2: panda_sdp,
                   3: lambda: million(Path(tmp), args.rows, args.baseline), 4: lambda: seeded(args.runs),
                   5: lambda: routes(Path(tmp), 200_000), 6: iterative}
        for k in sorted(only):
            figures[k]()


if __name__ == "__main__":
    main()

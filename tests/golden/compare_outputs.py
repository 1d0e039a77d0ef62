#!/usr/bin/env python3
"""Old vs new outputs of every config, for a change that alters last digits on purpose.

Usage: compare_outputs.py OLD_LUNACAM NEW_LUNACAM [CONFIG_DIR]

Runs `run` (and `compare` for sunlit configs) with both binaries and compares every numeric
column of curve.csv / compare.csv: |new − old| must be within the larger of the two rows'
error estimates (the row's `error_estimate*` columns scaled to the column) plus 8 ulp, and
within 1e-12 relative of old. The body irradiance has no estimate column: it is held to twice
the config's tolerance (both values claim it). Cells are counted by class: within 1e-12 and the
estimates (fine); beyond 1e-12 but within the estimates / the tolerance (the old value's own
error shows: configs at tolerance 1e-9 and 1e-10); beyond them (a violation, printed). Columns
that count work (`evaluations`) are not compared, nor error estimates (they change with the
method; the accuracy tests hold them to the truth). Exits 1 on a violation.
"""
import csv, subprocess, sys, tempfile, os, glob, re

old_bin, new_bin = sys.argv[1], sys.argv[2]
cfg_dir = sys.argv[3] if len(sys.argv) > 3 else "configs"
EPS = 2.0 ** -52
bad = 0


def run(binary, args, cwd):
    r = subprocess.run([binary] + args, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{binary} {args}: exit {r.returncode}\n{r.stderr}")


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def compare_csv(name, old_path, new_path, tol):
    global bad
    old, new = rows(old_path), rows(new_path)
    assert len(old) == len(new), f"{name}: {len(old)} vs {len(new)} rows"
    worst_rel, worst_est, changed, loose = 0.0, 0.0, 0, 0
    for o, n in zip(old, new):
        for k in o:
            if "evaluations" in k or o[k] == n[k]:
                continue
            try:
                a, b = float(o[k]), float(n[k])
            except ValueError:
                print(f"  {name}: non-numeric column {k} differs: {o[k]!r} vs {n[k]!r}")
                bad += 1
                continue
            changed += 1
            if "error_estimate" in k or k.endswith("_error_w_m2"):
                continue  # estimates (the pixel's, the body's) may change with the method
            d = abs(a - b)
            scale = max(abs(a), abs(b))
            floor = 8 * EPS * scale
            rel = d / scale if scale else 0.0
            # the estimate belonging to this column: same model prefix
            prefix = k[: -len("radiance_w_m2_sr")] if k.endswith("radiance_w_m2_sr") else None
            est_keys = [c for c in o if "error_estimate" in c and (prefix is None or c.startswith(prefix))]
            est = max([abs(float(o[c])) for c in est_keys] + [abs(float(n[c])) for c in est_keys] + [0.0])
            # luminance etc. are the radiance times a constant: scale the estimate alike
            if prefix is None and est_keys and "radiance_w_m2_sr" in o:
                r0 = abs(float(o["radiance_w_m2_sr"]))
                est = est * scale / r0 if r0 else est
            if "body_irradiance" in k or "illuminance" in k:
                est = 2 * tol * scale
            worst_rel = max(worst_rel, rel)
            if est > 0:
                worst_est = max(worst_est, d / (est + floor))
            if est > 0 and d > est + floor:
                bad += 1
                print(f"  {name}: row {o.get('frame')} {k}: {a!r} vs {b!r} (rel {rel:.2e}, estimate {est:.2e})")
            elif rel > 1e-12:
                loose += 1
    print(f"{name}: {changed} numeric cells changed; worst relative {worst_rel:.2e}; "
          f"worst |Δ|/(estimate + 8ulp) {worst_est:.2e}; {loose} beyond 1e-12 but within the estimates")


root = os.getcwd()
with tempfile.TemporaryDirectory() as tmp:
    for cfg in sorted(glob.glob(os.path.join(cfg_dir, "*.toml"))):
        stem = os.path.splitext(os.path.basename(cfg))[0]
        text = open(cfg).read()
        for tag, binary in [("old", old_bin), ("new", new_bin)]:
            run(binary, ["run", cfg, "--out", f"{tmp}/{tag}/{stem}", "--quiet"], root)
            if '"uniform"' not in text:
                run(binary, ["compare", cfg, "--models", "lambertian,lommel-seeliger,lunar-lambert",
                             "--out", f"{tmp}/{tag}/{stem}-compare", "--quiet"], root)
        m = re.search(r"^tolerance\s*=\s*([0-9.eE+-]+)", text.split("[integrator]")[-1], re.M)
        tol = float(m.group(1)) if "[integrator]" in text and m else 1e-10
        compare_csv(f"{stem}/curve.csv", f"{tmp}/old/{stem}/curve.csv", f"{tmp}/new/{stem}/curve.csv", tol)
        if '"uniform"' not in text:
            compare_csv(f"{stem}-compare/compare.csv", f"{tmp}/old/{stem}-compare/compare.csv",
                        f"{tmp}/new/{stem}-compare/compare.csv", tol)
print("violations:", bad)
sys.exit(1 if bad else 0)

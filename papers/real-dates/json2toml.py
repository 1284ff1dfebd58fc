"""Write the problem of a solution.json (its `config`) as a problem TOML, to re-solve it
(resolve.sh). Usage: python3 json2toml.py SOLUTION.json > PROBLEM.toml"""
import json, sys
d = json.load(open(sys.argv[1]))["config"]
def val(v):
    if isinstance(v, bool): return "true" if v else "false"
    if isinstance(v, str): return json.dumps(v)
    if isinstance(v, (int, float)): return repr(v)
    if isinstance(v, list): return "[" + ", ".join(val(x) for x in v) + "]"
    if isinstance(v, dict): return "{ " + ", ".join(f"{k} = {val(x)}" for k, x in v.items() if x is not None) + " }"
    raise TypeError(v)
out, tables = [], []
for k, v in d.items():
    if v is None: continue
    if isinstance(v, dict) and k in ("guess", "solver", "integrator"):
        tables.append((k, v))
    elif k == "vinf":
        for p, b in v.items(): tables.append((f"vinf.{p}", b))
    else:
        out.append(f"{k} = {val(v)}")
for name, t in tables:
    out.append(f"\n[{name}]")
    out += [f"{k} = {val(x)}" for k, x in t.items() if x is not None]
print("\n".join(out))

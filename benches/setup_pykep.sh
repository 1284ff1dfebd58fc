#!/usr/bin/env bash
# Set up the pykep 3 virtualenv used by benches/pykep_leg.py (idempotent).
#
#   bash benches/setup_pykep.sh        # from the repository root (/work/main)
#
# 1. creates benches/.venv (git-ignored) with python3.11 -m venv, if absent;
# 2. pip installs pykep==3.0.1 and numpy (skipped if already installed);
# 3. patches the 3.0.1 wheel, which ships without four JSON data files that
#    pykep/trajopt/gym/__init__.py loads at import time:
#        pykep/trajopt/gym/tops/_tops_cr3bp.json
#        pykep/trajopt/gym/tops/_tops_twobody.json
#        pykep/trajopt/gym/tops/_tops_ss.json
#        pykep/trajopt/gym/tops/_tops_mee.json
#    Without them `import pykep` dies with FileNotFoundError. We create each as an
#    empty JSON object `{}` (only the TOPS benchmark gym is affected; the leg and
#    Taylor-integrator API we benchmark does not use them). Rather than trusting a
#    hard-coded list, the loop below re-tries the import and creates whichever
#    file the FileNotFoundError names, until the import succeeds.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
py="$venv/bin/python"

if [[ ! -x "$py" ]]; then
    PY311="${PYTHON311:-python3.11}"
    command -v "$PY311" >/dev/null 2>&1 || PY311=python3
    "$PY311" -m venv "$venv"
fi

if ! "$venv/bin/pip" show pykep 2>/dev/null | grep -q '^Version: 3\.0\.1$' \
   || ! "$venv/bin/pip" show numpy >/dev/null 2>&1; then
    "$venv/bin/pip" install --quiet "pykep==3.0.1" numpy
fi

# Patch missing tops/*.json files (idempotent: existing files are never touched).
for _ in 1 2 3 4 5 6 7 8; do
    missing="$("$py" - <<'EOF'
import re, sys, traceback
try:
    import pykep  # noqa: F401
except FileNotFoundError as e:
    fn = e.filename or ""
    if re.search(r"pykep/trajopt/gym/tops/[^/]+\.json$", fn):
        print(fn)
        sys.exit(0)
    traceback.print_exc()
    sys.exit(2)
print("")
EOF
)"
    if [[ -z "$missing" ]]; then
        echo "pykep imports fine: $("$py" -c 'import pykep, heyoka; print("pykep", pykep.__version__ if hasattr(pykep, "__version__") else "?", "heyoka", heyoka.__version__)')"
        exit 0
    fi
    mkdir -p "$(dirname "$missing")"
    echo '{}' > "$missing"
    echo "created empty placeholder $missing"
done
echo "pykep still fails to import after patching" >&2
exit 1

# Sourced by scripts/demo, scripts/test, scripts/bench: creates/updates .venv from
# the project's own files (pyproject.toml) and installs missing Debian packages.
set -euo pipefail
HB_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
HB_VENV="${HILBENCH_VENV:-$HB_ROOT/.venv}"
HB_PY="${PYTHON:-python3}"

hb_log() { printf '[hilbench] %s\n' "$*" >&2; }

hb_venv() {
    local extras="${1:-}"
    local stamp="$HB_VENV/.hilbench-stamp"
    local want
    want="$(sha256sum "$HB_ROOT/pyproject.toml" | cut -c1-16)-$extras"
    if [[ ! -x "$HB_VENV/bin/python" ]]; then
        hb_log "creating virtual environment $HB_VENV"
        "$HB_PY" -m venv "$HB_VENV"
    fi
    if [[ ! -f "$stamp" || "$(cat "$stamp")" != "$want" ]]; then
        hb_log "installing hilbench${extras:+[$extras]} and its dependencies"
        "$HB_VENV/bin/python" -m pip install -q --disable-pip-version-check --upgrade pip >&2
        "$HB_VENV/bin/python" -m pip install -q --disable-pip-version-check -e "$HB_ROOT${extras:+[$extras]}" >&2
        echo "$want" > "$stamp"
    fi
    export PATH="$HB_VENV/bin:$PATH"
    # numba's on-disk JIT cache, portable between host and the vcan VM.
    export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$HB_ROOT/.cache/numba}"
}

# hb_apt PKG... : install Debian packages that are missing (needs root or sudo).
hb_apt() {
    local missing=()
    for p in "$@"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    [[ ${#missing[@]} -eq 0 ]] && return 0
    local SUDO=""
    if [[ $(id -u) -ne 0 ]]; then
        if command -v sudo >/dev/null; then SUDO="sudo"; else
            hb_log "missing Debian packages ${missing[*]} and not root: install them with apt-get"; return 1
        fi
    fi
    hb_log "apt-get install ${missing[*]}"
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq >&2 || true
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

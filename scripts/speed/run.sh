#!/usr/bin/env bash
# ae against CasADi + CVODES on benchmark B1 and the stiff test set, in one run.
#
#   scripts/speed/run.sh            # N = 100, 1000; rtol = atol = 1e-6 .. 1e-10 in half decades
#   scripts/speed/run.sh --quick    # N = 10, 100; rtol = 1e-7, 1e-8, 1e-9; one run each
#
# Environment: SIZES (e.g. "1,10,100,1000"), RTOLS (comma-separated), RUNS (timed runs,
# the median is reported), AIRFRAMES ("dsl components"), B1=0 or STIFF=0 skip a part,
# STIFF_RTOLS (the stiff set's tolerances; stiff_set's own list if unset).
# Makes the venv out/speed/venv (CasADi, numpy, scipy from PyPI, pinned) if missing.
# For each N and tolerance, ae and then CasADi run back to back, so that both meet the
# same load.
# Writes out/speed/*.json and out/speed/table.md. Progress on stderr.
set -euo pipefail

cd "$(dirname "$0")/../.."
OUT=out/speed
VENV=$OUT/venv
PINS=(casadi==3.8.2 numpy==2.4.6 scipy==1.17.1)

NINE_RTOLS=1e-6,3.1622776601683794e-7,1e-7,3.1622776601683795e-8,1e-8,3.1622776601683795e-9,1e-9,3.162277660168379e-10,1e-10
if [[ "${1:-}" == "--quick" ]]; then
    SIZES=${SIZES:-10,100}
    RTOLS=${RTOLS:-1e-7,1e-8,1e-9}
    RUNS=${RUNS:-1}
    AIRFRAMES=${AIRFRAMES:-dsl}
    STIFF_RTOLS=${STIFF_RTOLS:-1e-6,1e-8}
elif [[ -n "${1:-}" ]]; then
    echo "usage: $0 [--quick]" >&2
    exit 2
fi
SIZES=${SIZES:-100,1000}
RTOLS=${RTOLS:-$NINE_RTOLS}
RUNS=${RUNS:-3}
AIRFRAMES=${AIRFRAMES:-dsl components}
B1=${B1:-1}
STIFF=${STIFF:-1}
STIFF_RTOLS=${STIFF_RTOLS:-}
CORES=$(nproc --all)

say() { echo "== $*" >&2; }

mkdir -p "$OUT/parts"
if [[ ! -x $VENV/bin/python ]]; then
    say "making the venv $VENV (${PINS[*]})"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet "${PINS[@]}"
fi
PY=$VENV/bin/python
# One core for CasADi and numpy (the scripts set these too, before their imports).
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1

EXAMPLES=(--example b1_fleet)
if [[ $STIFF != 0 && -f examples/stiff_set.rs ]]; then
    EXAMPLES+=(--example stiff_set)
fi
say "cargo build --release ${EXAMPLES[*]}"
cargo build --release "${EXAMPLES[@]}" >&2
BIN=${CARGO_TARGET_DIR:-target}/release/examples

# Concatenates the JSON arrays $2... into $1.
merge() {
    "$PY" -c 'import json, sys
json.dump([r for f in sys.argv[2:] for r in json.load(open(f))], open(sys.argv[1], "w"), indent=1)' "$@"
}

BEFORE="$(uptime)"
say "machine: $CORES cores, $BEFORE"
if [[ $B1 != 0 ]]; then
    rm -f "$OUT"/ae_b1_*.json "$OUT/casadi_b1.json" "$OUT"/parts/*b1_*.json  # no stale variants
    say "B1 references (DOP853 at 1e-13 and CVODES at 1e-12) for N = $SIZES"
    "$PY" scripts/speed/b1_reference.py --n "$SIZES" --file "$OUT/b1_reference.json"
    THREADS=0
    if "$BIN/b1_fleet" --help | grep -q -- --threads; then
        THREADS=1
    fi
    variants=$AIRFRAMES
    if [[ $THREADS == 1 ]]; then
        variants="$variants dsl_threads2"
    fi
    declare -A parts=()
    for n in ${SIZES//,/ }; do
        say "B1, N = $n, $RUNS runs each ($(uptime))"
        for rtol in ${RTOLS//,/ }; do
            for variant in $variants; do
                part=$OUT/parts/ae_b1_${variant}_${n}_$rtol.json
                thread_args=()
                if [[ $variant == dsl_threads2 ]]; then
                    thread_args=(--threads 2)
                fi
                # Its one line of counts (no speed figures: not needed here).
                "$BIN/b1_fleet" --airframe "${variant%_threads2}" "${thread_args[@]}" --n "$n" \
                    --rtol "$rtol" --runs "$RUNS" --json "$part" --no-figures 2>/dev/null |
                    grep -A1 '^ *N ' | tail -n 1 | sed "s/^/ae $variant: /" >&2
                parts[$variant]+=" $part"
            done
            part=$OUT/parts/casadi_b1_${n}_$rtol.json
            "$PY" scripts/speed/b1_casadi.py --n "$n" --rtol "$rtol" --runs "$RUNS" --json "$part" 2>&1 |
                tail -n 1 | sed "s/^/CasADi: /" >&2
            parts[casadi]+=" $part"
        done
    done
    for variant in $variants; do
        # shellcheck disable=SC2086
        merge "$OUT/ae_b1_$variant.json" ${parts[$variant]}
    done
    # shellcheck disable=SC2086
    merge "$OUT/casadi_b1.json" ${parts[casadi]}
fi

if [[ $STIFF != 0 ]]; then
    rm -f "$OUT/ae_stiff.json" "$OUT/casadi_stiff.json"
fi
if [[ $STIFF != 0 && -x $BIN/stiff_set && -f examples/stiff_set.rs ]]; then
    say "ae stiff set"
    "$BIN/stiff_set" ${STIFF_RTOLS:+--rtol "$STIFF_RTOLS"} --runs "$RUNS" --json "$OUT/ae_stiff.json" >&2
    say "CasADi + CVODES stiff set"
    "$PY" scripts/speed/stiff_cvodes.py --ae "$OUT/ae_stiff.json" --json "$OUT/casadi_stiff.json" \
        --runs "$RUNS"
elif [[ $STIFF != 0 ]]; then
    say "no stiff_set example: the stiff set is skipped"
fi
AFTER="$(uptime)"
say "machine after the runs: $AFTER"

# The table, from whatever JSON there is (a part skipped keeps its last results).
ARGS=()
for variant in dsl components dsl_threads2; do
    label="ae ${variant/_threads2/, 2 threads}"
    if [[ -f $OUT/ae_b1_$variant.json ]]; then
        ARGS+=(--ae "$label=$OUT/ae_b1_$variant.json")
    fi
done
if [[ -f $OUT/casadi_b1.json ]]; then
    ARGS+=(--casadi "$OUT/casadi_b1.json")
fi
if [[ -f $OUT/ae_stiff.json && -f $OUT/casadi_stiff.json ]]; then
    ARGS+=(--ae-stiff "$OUT/ae_stiff.json" --casadi-stiff "$OUT/casadi_stiff.json")
fi
"$PY" scripts/speed/compare.py "${ARGS[@]}" --reference "$OUT/b1_reference.json" --out "$OUT/table.md"
printf '\nMachine (%s cores; uptime), before: %s; after: %s\n' "$CORES" "$BEFORE" "$AFTER" |
    tee -a "$OUT/table.md"

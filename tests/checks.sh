# Sourced by the shell tests: `check NAME EXPR` evaluates EXPR, prints
# "ok: NAME" or "FAILED: NAME" and counts it; `checks_done` ends the script
# with 1 if a check failed or none ran, else 0.
fail=0
ran=0
check() { ran=$((ran + 1)); if eval "$2"; then echo "ok: $1"; else echo "FAILED: $1"; fail=1; fi; }
checks_done() {
    [ "$ran" -gt 0 ] || { echo "FAILED: no check ran"; exit 1; }
    exit $fail
}

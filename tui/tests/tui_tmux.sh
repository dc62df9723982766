#!/usr/bin/env bash
# The dashboard as a person uses it: started from a shell in a detached tmux session of a fixed
# size, keys sent, the pane captured. Checks that the order bars and the rev/min change while
# it runs, that space pauses, that ? shows the help, that a resize redraws, and that q gives
# back a sane shell.
#
#   tui/tests/tui_tmux.sh [--bin PATH] [--save-screen FILE] [-- ARGS FOR brake-tui]
#   (default bin target/release/brake-tui; default args: the FMU at target/fmu/BrakeCorner.fmu;
#   paths are taken from the workspace root, two folders up from this script)
set -euo pipefail
cd "$(dirname "$0")/../.."

bin=target/release/brake-tui
save_screen=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --save-screen) save_screen="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "tui_tmux: unknown argument $1" >&2; exit 2 ;;
  esac
done
args=("$@")

command -v tmux >/dev/null || { echo "tui_tmux: tmux is not installed (scripts/setup.sh installs it)" >&2; exit 1; }
[ -x "$bin" ] || { echo "tui_tmux: no dashboard binary at $bin (cargo build --release -p brake-tui)" >&2; exit 1; }
if [ ${#args[@]} -eq 0 ] && [ ! -f target/fmu/BrakeCorner.fmu ]; then
  echo "tui_tmux: no FMU at target/fmu/BrakeCorner.fmu: build it with \`cargo run --release -p fmu\`" >&2
  exit 1
fi

session="brake-tui-test-$$"
work=$(mktemp -d)
cleanup() { tmux kill-session -t "$session" 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT

fail() {
  echo "tui_tmux: FAIL: $*" >&2
  echo "--- last screen ---" >&2
  tmux capture-pane -p -t "$session" >&2 2>/dev/null || true
  exit 1
}
capture() { tmux capture-pane -p -t "$session"; }
# The rows of the order bars and the rev/min readout, the parts that must move.
bars() { grep -oE '^│order [1-5] [^│]*' <<<"$1"; }
rpm() { grep -oE '[0-9]+\.[0-9] rev/min' <<<"$1" | head -1; }

prompt='tui-test$ '
tmux new-session -d -s "$session" -x 160 -y 48 "env PS1='$prompt' bash --norc --noprofile"
sleep 0.5
tmux send-keys -t "$session" "stty -g > $work/stty-before" Enter
tmux send-keys -t "$session" "clear; $(printf '%q ' "$bin" "${args[@]}")" Enter

# The first order frame needs one window (1 s of simulated time, 1.3 s at 0.75x).
for _ in $(seq 1 40); do
  sleep 0.25
  screen=$(capture)
  grep -qE '^│order 2 .*[0-9]\.[0-9]{3}│' <<<"$screen" && break
done
grep -q 'Order tracks' <<<"$screen" || fail "the dashboard did not open"
grep -qE '^│order 2 .*[0-9]\.[0-9]{3}│' <<<"$screen" || fail "no order amplitude appeared"
first=$(capture)
sleep 1
second=$(capture)
[ "$(rpm "$first")" != "$(rpm "$second")" ] || fail "rev/min did not change in 1 s: $(rpm "$first")"
[ "$(bars "$first")" != "$(bars "$second")" ] || fail "the order bars did not change in 1 s"
for label in "order 1" "order 2" "order 3" "order 4" "order 5"; do
  grep -q "$label" <<<"$second" || fail "bar '$label' missing"
done
grep -qE 'regime +(full contact|single-sided impacts|double-sided impacts)' <<<"$second" || fail "no regime shown"
grep -qE '[0-9]+ fps' <<<"$second" || fail "no frame rate in the status line"
echo "tui_tmux: running: $(rpm "$first") -> $(rpm "$second"), bars changed"

tmux send-keys -t "$session" ' '
sleep 0.5
paused=$(capture)
grep -q 'paused' <<<"$paused" || fail "space did not pause"
sleep 0.7
[ "$(rpm "$paused")" = "$(rpm "$(capture)")" ] || fail "rev/min moved while paused"
tmux send-keys -t "$session" ' '

tmux send-keys -t "$session" '?'
sleep 0.4
grep -q 'pause / resume' <<<"$(capture)" || fail "? did not show the help"
tmux send-keys -t "$session" Escape
sleep 0.4
grep -q 'pause / resume' <<<"$(capture)" && fail "Esc did not close the help"

# A smaller and a larger window: the panels are laid out again, nothing is left over.
tmux resize-window -t "$session" -x 100 -y 30
sleep 0.5
small=$(capture)
grep -q 'Order tracks' <<<"$small" && grep -q 'rev/min' <<<"$small" || fail "the dashboard did not redraw at 100x30"
[ "$(wc -l <<<"$small")" -le 30 ] || fail "more lines than the resized pane"
tmux resize-window -t "$session" -x 160 -y 48
sleep 0.5
grep -qE '^└.*┘└.*┘$' <<<"$(capture | tail -2 | head -1)" || fail "the chart panels did not fill the pane after growing back"

if [ -n "$save_screen" ]; then
  # A moment of the stop worth showing: double-sided impacts, order 2 near its resonance
  # (about 7.5 s into the stop, ≈ 640 rev/min), reached at 5x.
  tmux send-keys -t "$session" r
  for _ in $(seq 1 3); do tmux send-keys -t "$session" '+'; done
  for _ in $(seq 1 100); do
    sleep 0.05
    t=$(grep -oE '^ t +[0-9]+\.[0-9]+ s' <<<"$(capture)" | grep -oE '[0-9]+\.[0-9]+' || echo 0)
    awk -v t="$t" 'BEGIN { exit !(t >= 7.4) }' && break
  done
  tmux send-keys -t "$session" ' '
  sleep 0.3
  capture > "$save_screen"
  echo "tui_tmux: saved the screen at t = $t s to $save_screen"
fi

tmux send-keys -t "$session" q
sleep 1
after=$(capture)
grep -q 'Order tracks' <<<"$after" && fail "q did not leave the dashboard (or the alternate screen stayed)"
tail_line=$(grep -v '^$' <<<"$after" | tail -1)
[ "$tail_line" = "${prompt% }" ] || [ "$tail_line" = "$prompt" ] || fail "no shell prompt after q (last line: '$tail_line')"
tmux send-keys -t "$session" "stty -g > $work/stty-after" Enter
sleep 0.5
cmp -s "$work/stty-before" "$work/stty-after" || fail "terminal modes changed: $(cat "$work/stty-before") -> $(cat "$work/stty-after")"
echo "tui_tmux: q left a clean shell (prompt back, terminal modes restored)"
echo "1 passed, 0 failed"

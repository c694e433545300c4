#!/usr/bin/env bash
# Rebuild the figures in docs/img from the shipped experiments and a few walks
# (what docs/experiments.md and the README show), then the findings they quote:
#   bash scripts/make_doc_figures.sh            # about 8 minutes on 2 cores
#   bash scripts/make_doc_figures.sh --figures  # the figures only (docs/data/findings.json untouched)
set -euo pipefail
FIGURES_ONLY=$([ "${1:-}" = "--figures" ] && echo 1 || echo 0)
cd "$(dirname "$0")/.."
H=.venv/bin/hexcpg
R=runs/docs
I=docs/img
mkdir -p "$R" "$I"
# fresh stores: a store resumes by the points' options, so rows analysed by an older analysis would be kept
for e in gait-speeds gait-ranking oscillator-speed phase-scan mapping turning-radius oscillator-turning ramp steps gait-transition terrain; do
  rm -rf "${R:?}/$e"
  $H sweep "$e" --out "$R/$e" -q
done
$H plot "$R/gait-speeds" --x gait --y speed --out "$I/gait-speeds.png"
for p in freq mu alpha; do $H plot "$R/oscillator-speed" --x $p --y speed --hue gait --out "$I/oscillator-speed-$p.png"; done
$H plot "$R/phase-scan" --x phase --y speed --out "$I/phase-scan-speed.png"
$H plot "$R/phase-scan" --x phase --y gait_class --out "$I/phase-scan-class.png"
$H plot "$R/mapping" --x hip_scale --y hip_offset --z speed --min-over gait --mark 0.277,1.21 --out "$I/mapping-all-gaits.png"
for g in wave ripple tripod; do
  $H plot "$R/mapping" --where gait=$g --x hip_scale --y hip_offset --z speed --mark 0.277,1.21 --out "$I/mapping-$g.png"
done
$H plot "$R/turning-radius" --where turn_mode=amplitude --x turn --y radius --hue gait --also predicted_radius_hip --logy --out "$I/turning-radius.png"
$H plot "$R/turning-radius" --where gait=tripod --x turn --y radius --hue turn_mode --logy --out "$I/turning-mechanisms.png"
$H plot "$R/oscillator-turning" --x osc_shift --y radius --hue gait --logy --out "$I/oscillator-turning.png"
for e in ramp steps; do
  x=$([ $e = ramp ] && echo slope || echo step_height)
  $H plot "$R/$e" --x $x --y reached_top --hue gait --out "$I/$e-success.png"
  $H plot "$R/$e" --x $x --y incline_speed --hue gait --out "$I/$e-speed.png"
done
$H plot "$R/terrain" --x terrain --y crossed_to_end --hue controller --out "$I/terrain-crossed.png"
$H plot "$R/gait-transition" --x speed --y cot --hue gait --out "$I/cot-speed.png"
$H plot "$R/gait-transition" --x freq --y cot --hue gait --out "$I/cot-freq.png"
for g in wave ripple tripod; do
  $H walk --gait $g --duration 20 --no-video --no-viewer --out "$R/walk-$g" --overwrite -q
  cp "$R/walk-$g/gait.png" "$I/gait-$g.png"
done
cp "$R/walk-tripod/path.png" "$I/path-tripod.png"
$H walk --gait tripod --terrain steps --step-height 0.03 --terrain-start 0.6 --duration 12 --no-video --no-viewer \
  --out "$R/steps-walk" --overwrite -q
cp "$R/steps-walk/path.png" "$I/steps-path.png"
rm -rf "$R/cpg-tripod" && $H cpg --gait tripod --duration 10 --out "$R/cpg-tripod" -q
for f in oscillator phase_shift_neuron chain leg_outputs; do cp "$R/cpg-tripod/$f.png" "$I/"; done
cp "$R/walk-tripod/phases.png" "$I/phases-tripod.png"
$H walk --gait tripod --terrain mixed --terrain-seed 3 --duration 20 --no-video --no-viewer --out "$R/mixed" --overwrite -q
cp "$R/mixed/path.png" "$I/mixed-path.png"
$H walk --gait tripod --turn 0.4 --duration 30 --no-video --no-viewer --out "$R/circle" --overwrite -q
cp "$R/circle/path.png" "$I/circle-path.png"
$H walk --gait tripod --turn-schedule 0:0.45,11:0.45,12:-0.45 --duration 26 --no-video --no-viewer --out "$R/slalom" --overwrite -q
cp "$R/slalom/path.png" "$I/figure-eight.png"
$H walk --duration 36 --schedule "0:gait=wave,freq=2.0;12:gait=ripple,freq=1.8;24:gait=tripod,freq=2.2" --transition 3 \
  --no-video --no-viewer --out "$R/transition" --overwrite -q
cp "$R/transition/gait.png" "$I/transition.png"
.venv/bin/python scripts/controller_stills.py --out "$I"
$H compare-circuits --out "$R/circuits" -q
cp "$R/circuits/lock_in.png" "$R/circuits/frequency_mismatch.png" "$I/"
.venv/bin/python scripts/readme_pictures.py --out "$I"     # walk.png, steps-frame.png, viewer.png
[ "$FIGURES_ONLY" = 1 ] || .venv/bin/python scripts/findings.py --runs "$R" --out docs/data/findings.json

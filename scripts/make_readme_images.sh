#!/usr/bin/env bash
# Regenerates the README's pictures in docs/images/ from runs of the built tool:
#   strip.png           the default gait's strip of poses (hexo id on the shipped model and gait)
#   torques_opensim.png the wearer's joint moments on OpenSim's subject01 (right cycle) over OpenSim's
#                       own inverse dynamics of the trial (hexo id --compare)
# Usage: scripts/make_readme_images.sh [HEXO_BINARY [SHARED_DATA_DIR]]
set -euo pipefail
cd "$(dirname "$0")/.."
hexo="${1:-./build/hexo}"
data="${2:-../shared/data}"
trial="$data/opensim_gait10dof_subject01_walk"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$hexo" id --out "$tmp/default" > /dev/null
"$hexo" id --model models/subject01_exo.urdf --gait "$trial/IK/subject01_walk_IK.mot" \
    --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 \
    --cycle right --compare "$trial/ID/Results/subject01_walk_ID.sto" --out "$tmp/opensim" > /dev/null
mkdir -p docs/images
cp "$tmp/default/strip.png" docs/images/strip.png
cp "$tmp/opensim/torques_human.png" docs/images/torques_opensim.png
ls -l docs/images

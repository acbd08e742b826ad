#!/usr/bin/env bash
# The main job: install, build, then design the paper's Section 4 example and print the design report.
# (The simulated formation and the figures in results/ come with formation_control and the figures script.)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$REPO_ROOT"
bash scripts/install_deps.sh
build_workspace
source_workspace
mkdir -p results
design_tool="$REPO_ROOT/devel/lib/observer_design/design_formation"
"$design_tool" scenarios/paper_section4.yaml -o results/paper_section4.design.yaml --report results/paper_section4.report.txt
cat results/paper_section4.report.txt

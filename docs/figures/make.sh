#!/bin/sh
# Redraw the documentation's figures from the bundled files: sh docs/figures/make.sh
# (from the top of the repository, icrgraph installed). Every figure is one command; the
# paper's and the maps are drawn in the paper style at 200 dpi, the others as the screen
# shows them.
set -e
cd "$(dirname "$0")"
paper="--style paper --dpi 200 --overwrite"
icrgraph plot --centres -o paper-fig1-centres.png $paper
icrgraph plot --icr --without 4 -o paper-fig1-sm-b-kennedy.png $paper
icrgraph plot --circle-diagram --without 5 -o paper-fig2-sm-a.png $paper
icrgraph plot --circle-diagram --without 4 -o paper-fig2-sm-b.png $paper
icrgraph avoid --lambda 3 --plot paper-fig3-before-after.png $paper > /dev/null
icrgraph self-motion -o baron2018-rpr-self-motion.png --overwrite > /dev/null
icrgraph plot cam-follower --icr -o cam-follower.png --overwrite
icrgraph plot slotted-3rpr --centres -o slotted-3rpr-centres.png --overwrite
icrgraph toggles fourbar --plot toggles-fourbar.png --overwrite > /dev/null
icrgraph centrode fourbar 1,3 --range 0:360:121 --plot centrodes-fourbar.png \
    --animate centrodes-fourbar.gif --overwrite > /dev/null
if [ "${1:-}" = "--all" ]; then   # the maps and the plans: a minute more
    icrgraph map --grid 200 -o baron2018-rpr-map.png $paper
    icrgraph map --grid 200 --maximize -o baron2018-rpr-map-maximized.png $paper
    icrgraph map 3rpr --grid 120 -o 3rpr-map.png $paper
    icrgraph map 3prrr --grid 120 -o 3prrr-map.png $paper
    icrgraph map 3rrr --type inverse -o map-inverse-3rrr.png $paper
    plans="$(mktemp -d)"   # the plans' YAML and CSV are not figures: written aside, removed
    icrgraph plan baron2018-rpr ../planning-path.yaml --clearance 0.1 --method all \
        -o "$plans/plan.yaml" --plot planning.png --animate planning.gif --overwrite > /dev/null
    rm -rf "$plans"
fi

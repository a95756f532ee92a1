#!/bin/sh
# Regenerate the committed sample meshes with the hexgen found on PATH (or $HEXGEN).
# usage: sh samples/regenerate.sh [DIR]   (DIR defaults to the directory of this script)
# Every sample is written to standard output and redirected, so its history record holds
# exactly the arguments listed in samples/README.md.
set -eu
HEXGEN=${HEXGEN:-hexgen}
dir=${1:-$(dirname "$0")}
"$HEXGEN" box 8 8 8 > "$dir/box8.hexmesh"
"$HEXGEN" cylinder > "$dir/cylinder.hexmesh"
"$HEXGEN" part --angular 6 --radial 4 --layers 3 --boss-layers 2 > "$dir/part.hexmesh"
"$HEXGEN" blocks > "$dir/blocks.hexmesh"

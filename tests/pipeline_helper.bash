# Shared by pipeline.bats and full/pipeline.bats: the coarsening pipeline by hand.

interior_valences() {
	hexquality --json "$1" | python3 -c 'import json,sys; print(" ".join(sorted(json.load(sys.stdin)["valence"]["interior"])))'
}

# pipe IN SELECT RATIO OUT [LAYERS]: the whole pipeline, smoothing LAYERS rings (default 1,
# hexsmooth's default; hexcoarsen's is 2) after it and in the layout's look-ahead
pipe() {
	hexpillow $2 < "$1" | hexlayout --ratio "$3" --smooth-layers "${5:-1}" | hexpredict | hexcollapse |
		hexextract | hexsmooth --layers "${5:-1}" > "$4"
}
# pass IN SELECT RATIO OUT [LAYERS]: one pass as hexcoarsen runs it (LAYERS smoothing rings,
# default 2; the collapse and the extraction without their gates, the smoothing untangling
# what they fold)
pass() {
	hexpillow $2 < "$1" | hexlayout --ratio "$3" --smooth-layers "${5:-2}" | hexpredict | hexcollapse --no-check |
		hexextract --no-check | hexsmooth --untangle --layers "${5:-2}" > "$4"
}


#!/bin/sh
# Sheet extraction, column collapse and prediction on a 1,000,000-hex box (binary stream):
# best of 3 wall times against a plain read + write (hexcollapse on a stream without a layout
# passes it through: read, basic checks, write) and against hexquality --json; peak RSS.
# Prints "key value" lines.  Run from the repo root after make.
set -e
cd "$(dirname "$0")/../.."
. tests/bench/lib.sh
hexes=$((n * n * n))
bin/hexgen box $n $n $n -b > "$tmp/b.hexb"
# A layout in the middle of the box: the column through the bottom quad at (n/2, n/2) and the
# sheet x in [n/2, n/2+1] (1-based node id of (i,j,k) = 1 + i + (n+1)(j + (n+1)k)).
h=$((n / 2))
id() { echo $((1 + $1 + (n + 1) * ($2 + (n + 1) * $3))); }
q="$(id $h $h 0),$(id $((h + 1)) $h 0),$(id $((h + 1)) $((h + 1)) 0),$(id $h $((h + 1)) 0)"
e="$(id $h 0 0),$(id $((h + 1)) 0 0)"
{
	bin/hexgen box $n $n $n -a | sed '$d'
	printf '@extract - nodeid 1 i32x2\n%s\n@end\n' "$(echo "$e" | tr , ' ')"
} | bin/hexcollapse -b > "$tmp/l.hexb"
echo "hexes $hexes"
pass=$(best bin/hexcollapse "$tmp/b.hexb")
ext=$(best bin/hexextract --edge "$e" "$tmp/b.hexb")
col=$(best bin/hexcollapse --quad "$q" "$tmp/b.hexb")
pred=$(best bin/hexpredict --json "$tmp/l.hexb")
echo "read_write_s $pass"
echo "hexextract_one_sheet_s $ext"
echo "hexcollapse_one_column_s $col"
echo "hexpredict_json_one_sheet_s $pred"
echo "hexextract_peak_rss_mib $(rss_mib bin/hexextract --edge "$e" "$tmp/b.hexb")"
echo "hexcollapse_peak_rss_mib $(rss_mib bin/hexcollapse --quad "$q" "$tmp/b.hexb")"
echo "ratio_extract_over_read_write $(ratio "$ext" "$pass")"
q_json=""
if [ -x bin/hexquality ]; then q_json=bin/hexquality; elif command -v hexquality > /dev/null; then q_json=hexquality; fi
if [ -n "$q_json" ]; then
	qj=$(best $q_json --json "$tmp/b.hexb")
	echo "hexquality_json_s $qj"
	echo "ratio_extract_over_hexquality_json $(ratio "$ext" "$qj")"
	echo "ratio_collapse_over_hexquality_json $(ratio "$col" "$qj")"
else
	echo "hexquality_json_s not-built"
fi

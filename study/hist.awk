# Scaled-Jacobian histograms as SVG (the thesis's Figures 4-3, 4-7, 4-8, 4-11): the two series
# side by side, "without" prediction on the left and "with" on the right, on the same scale;
# bins of 0.05 from 0 to 1 plus one bin below 0.  Every text is escaped for XML.
# Input: lines "series value" (series 1 = with, 2 = without).  -v title=... -v label1= -v label2=
function esc(s) { gsub(/&/, "\\&amp;", s); gsub(/</, "\\&lt;", s); gsub(/>/, "\\&gt;", s); gsub(/"/, "\\&quot;", s); return s }
BEGIN { nb = 21 }
{
	v = $2 + 0
	b = v < 0 ? 0 : int(v / 0.05) + 1
	if (b > 20) b = 20
	n[$1, b]++
	tot[$1]++
}
# panel(s, x0, label): one histogram with its axes, x0 its left edge.
function panel(s, x0, label, color,   k, b, x, y, h, lab, bw) {
	bw = (PW - L - 10) / nb
	printf "<text x=\"%.1f\" y=\"%d\" font-size=\"12\" font-weight=\"bold\">%s (%d hexes)</text>\n", x0 + L, T - 8, esc(label), tot[s]
	printf "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"black\"/>\n", x0 + L, B, x0 + PW - 10, B
	printf "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"black\"/>\n", x0 + L, T, x0 + L, B
	for (k = 0; k <= 4; k++) {
		y = B - (B - T) * k / 4
		printf "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%.1f%%</text>\n", x0 + L - 4, y + 4, max * k / 4
	}
	for (b = 0; b < nb; b++) {
		x = x0 + L + b * bw
		lab = b == 0 ? "<0" : sprintf("%.1f", (b - 1) * 0.05)
		if (b == 0 || b % 4 == 1) printf "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%s</text>\n", x + bw / 2, B + 14, esc(lab)
		if (!tot[s]) continue
		h = (B - T) * (100 * n[s, b] / tot[s]) / max
		printf "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\"><title>%s: %d hexes (%.1f%%)</title></rect>\n",
			x + 0.5, B - h, bw - 1, h, color, esc(lab), n[s, b], 100 * n[s, b] / tot[s]
	}
	if (!tot[s]) printf "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">no result</text>\n", x0 + PW / 2, (T + B) / 2
	printf "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">scaled Jacobian</text>\n", x0 + (PW + L) / 2, B + 30
}
END {
	PW = 420; W = 2 * PW; H = 350; L = 50; B = 300; T = 50
	max = 1
	for (s = 1; s <= 2; s++) for (b = 0; b < nb; b++) if (tot[s] && 100 * n[s, b] / tot[s] > max) max = 100 * n[s, b] / tot[s]
	max = 5 * int((max + 4.999) / 5) # a round top: 5% steps
	printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"11\">\n", W, H, W, H
	printf "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", W, H
	printf "<text x=\"%d\" y=\"18\" font-size=\"14\">%s</text>\n", L, esc(title)
	panel(2, 0, label2, "#c05621")
	panel(1, PW, label1, "#2b6cb0")
	printf "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">share of the region's hexes per bin of 0.05</text>\n", W / 2, H - 4
	print "</svg>"
}

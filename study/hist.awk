# Scaled-Jacobian histograms as SVG (the thesis's Figures 4-3, 4-7, 4-8, 4-11): two series,
# "with" and "without" prediction, bins of 0.05 from 0 to 1 plus one bin below 0.
# Input: lines "series value" (series 1 = with, 2 = without).  -v title=... -v label1= -v label2=
BEGIN { nb = 21 }
{
	v = $2 + 0
	b = v < 0 ? 0 : int(v / 0.05) + 1
	if (b > 20) b = 20
	n[$1, b]++
	tot[$1]++
}
END {
	W = 760; H = 360; L = 60; B = 300; T = 40; bw = (W - L - 20) / nb
	max = 1
	for (s = 1; s <= 2; s++) for (b = 0; b < nb; b++) if (tot[s] && 100 * n[s, b] / tot[s] > max) max = 100 * n[s, b] / tot[s]
	printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" font-size=\"11\">\n", W, H
	printf "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", W, H
	printf "<text x=\"%d\" y=\"20\" font-size=\"14\">%s</text>\n", L, title
	printf "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"black\"/>\n", L, B, W - 20, B
	printf "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"black\"/>\n", L, T, L, B
	for (k = 0; k <= 4; k++) {
		y = B - (B - T) * k / 4
		printf "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%.0f%%</text>\n", L - 4, y + 4, max * k / 4
	}
	for (b = 0; b < nb; b++) {
		x = L + b * bw
		lab = b == 0 ? "<0" : sprintf("%.2f", (b - 1) * 0.05)
		if (b % 2 == 1 || b == 0) printf "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%s</text>\n", x + bw / 2, B + 14, lab
		for (s = 1; s <= 2; s++) {
			if (!tot[s]) continue
			h = (B - T) * (100 * n[s, b] / tot[s]) / max
			printf "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\"><title>%s: %d</title></rect>\n",
				x + (s - 1) * bw / 2, B - h, bw / 2 - 1, h, s == 1 ? "#2b6cb0" : "#c05621", s == 1 ? label1 : label2, n[s, b]
		}
	}
	printf "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">scaled Jacobian (region hexes), share of hexes per bin</text>\n", (W + L) / 2, B + 32
	printf "<rect x=\"%d\" y=\"30\" width=\"10\" height=\"10\" fill=\"#2b6cb0\"/><text x=\"%d\" y=\"39\">%s (%d hexes)</text>\n", W - 260, W - 245, label1, tot[1]
	printf "<rect x=\"%d\" y=\"46\" width=\"10\" height=\"10\" fill=\"#c05621\"/><text x=\"%d\" y=\"55\">%s (%d hexes)</text>\n", W - 260, W - 245, label2, tot[2]
	print "</svg>"
}

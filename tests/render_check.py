#!/usr/bin/python3
"""Render pages in headless Chromium and check what a reader sees: the DOM has no XML parse
error, the screenshot is not blank, the console reports no error.  Usage: render_check.py
FILE...; prints one line per failure, exit 1 if any."""
import os, subprocess, sys, tempfile

import vtk  # python3-vtk9: its PNG reader spares a dependency


def chromium(args, profile):
    base = ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--no-first-run", "--user-data-dir=" + profile, "--enable-logging=stderr", "--v=0"]
    return subprocess.run(base + args, capture_output=True, text=True, timeout=120)


def blank(png):
    r = vtk.vtkPNGReader()
    r.SetFileName(png)
    r.Update()
    img = r.GetOutput()
    if img.GetNumberOfPoints() == 0:
        return True
    a = img.GetPointData().GetScalars()
    first = a.GetTuple(0)
    return all(a.GetTuple(i) == first for i in range(0, a.GetNumberOfTuples(), 7))


bad = []
for f in sys.argv[1:]:
    url = "file://" + os.path.abspath(f)
    with tempfile.TemporaryDirectory() as prof, tempfile.TemporaryDirectory() as out:
        dom = chromium(["--dump-dom", url], prof)
        if dom.returncode != 0 or "parsererror" in dom.stdout or not dom.stdout.strip():
            bad.append("%s: the browser could not parse it" % f)
        errs = [l for l in dom.stderr.splitlines() if "CONSOLE" in l and ("rror" in l or "Uncaught" in l)]
        if errs:
            bad.append("%s: console: %s" % (f, errs[0]))
        png = os.path.join(out, "shot.png")
        shot = chromium(["--window-size=1000,800", "--screenshot=" + png, url], prof)
        if shot.returncode != 0 or not os.path.exists(png):
            bad.append("%s: no screenshot" % f)
        elif blank(png):
            bad.append("%s: the page renders blank" % f)
print("\n".join(bad))
sys.exit(1 if bad else 0)

// Cube-sphere shell between spheres of radius 1 and 2: six blocks, the cube's faces
// projected onto both spheres (8 x 8 transfinite patches bounded by great-circle arcs)
// joined by 4 radial layers.  Curved inner and outer walls, valence-3 curves at the
// cube's corners.  Ids: points 100+i (inner) and 200+i (outer) for cube corner i (bit 0 x,
// bit 1 y, bit 2 z); arcs 1000*(r+1)+10*i+b from corner i along bit b; radial lines 3000+i.
Ri = 1.0; Ro = 2.0; N = 9; L = 5;
Point(1) = {0, 0, 0};
s = 1 / Sqrt(3);
For r In {0:1}
  R = Ri; If (r == 1) R = Ro; EndIf
  For i In {0:7}
    Point(100 * (r + 1) + i) = {R * s * (2 * (i % 2) - 1), R * s * (2 * (Floor(i / 2) % 2) - 1), R * s * (2 * Floor(i / 4) - 1)};
  EndFor
EndFor
For r In {0:1}
  For i In {0:7}
    For b In {0:2}
      If ((Floor(i / 2^b) % 2) == 0)
        Circle(1000 * (r + 1) + 10 * i + b) = {100 * (r + 1) + i, 1, 100 * (r + 1) + i + 2^b};
      EndIf
    EndFor
  EndFor
EndFor
For i In {0:7}
  Line(3000 + i) = {100 + i, 200 + i};
EndFor
// radial side surfaces, one per cube edge (corner i along bit b): planar
For i In {0:7}
  For b In {0:2}
    If ((Floor(i / 2^b) % 2) == 0)
      Curve Loop(4000 + 10 * i + b) = {1000 + 10 * i + b, 3000 + i + 2^b, -(2000 + 10 * i + b), -(3000 + i)};
      Plane Surface(4000 + 10 * i + b) = {4000 + 10 * i + b};
    EndIf
  EndFor
EndFor
// the 6 faces: bit b fixed at v, spanned by bits c and d
f = 0;
For b In {0:2}
  For v In {0:1}
    c = (b + 1) % 3; d = (b + 2) % 3;
    i0 = v * 2^b; i1 = i0 + 2^c; i3 = i0 + 2^d;
    For r In {0:1}
      o = 1000 * (r + 1);
      Curve Loop(5000 + 10 * f + r) = {o + 10 * i0 + c, o + 10 * i1 + d, -(o + 10 * i3 + c), -(o + 10 * i0 + d)};
      Surface(5000 + 10 * f + r) = {5000 + 10 * f + r} In Sphere {1};
    EndFor
    Surface Loop(6000 + f) = {5000 + 10 * f, 5000 + 10 * f + 1, 4000 + 10 * i0 + c, 4000 + 10 * i1 + d,
                              4000 + 10 * i3 + c, 4000 + 10 * i0 + d};
    Volume(6000 + f) = {6000 + f};
    f = f + 1;
  EndFor
EndFor
Transfinite Curve{1000:2999} = N;
Transfinite Curve{3000:3007} = L;
Transfinite Surface{:}; Recombine Surface{:};
Transfinite Volume{:};
Physical Volume("shell") = {6000:6005};

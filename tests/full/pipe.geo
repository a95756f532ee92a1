// Thick-walled pipe: an annulus (inner radius 1, outer 2) meshed by transfinite quads in four
// quarter sectors, recombined, extruded 4 along z in 8 layers.  Curved inner and outer walls.
Ri = 1.0; Ro = 2.0; H = 4.0;
Na = 9;  // nodes per quarter arc (32 cells around)
Nr = 5;  // nodes through the wall (4 cells)
Point(1) = {0, 0, 0};
For k In {0:3}
  Point(10 + k) = {Ri * Cos(k * Pi / 2), Ri * Sin(k * Pi / 2), 0};
  Point(20 + k) = {Ro * Cos(k * Pi / 2), Ro * Sin(k * Pi / 2), 0};
EndFor
For k In {0:3}
  Circle(10 + k) = {10 + k, 1, 10 + (k + 1) % 4};
  Circle(20 + k) = {20 + k, 1, 20 + (k + 1) % 4};
  Line(30 + k) = {10 + k, 20 + k};
EndFor
For k In {0:3}
  Curve Loop(40 + k) = {30 + k, 20 + k, -(30 + (k + 1) % 4), -(10 + k)};
  Plane Surface(40 + k) = {40 + k};
EndFor
Transfinite Curve{10:13, 20:23} = Na;
Transfinite Curve{30:33} = Nr;
Transfinite Surface{40:43}; Recombine Surface{40:43};
v[] = Extrude {0, 0, H} { Surface{40:43}; Layers{8}; Recombine; };
Physical Volume("pipe") = {v[1], v[7], v[13], v[19]};

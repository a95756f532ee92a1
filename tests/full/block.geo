// 12 x 12 x 6 transfinite block of unit cells, recombined and extruded: an all-hex mesh as
// Gmsh writes it (no classification; hexcoarsen's stages classify from dihedral angles).
Point(1) = {0, 0, 0}; Point(2) = {12, 0, 0}; Point(3) = {12, 12, 0}; Point(4) = {0, 12, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Transfinite Curve{1:4} = 13;
Transfinite Surface{1}; Recombine Surface{1};
v[] = Extrude {0, 0, 6} { Surface{1}; Layers{6}; Recombine; };
Physical Volume("block") = {v[1]};

# The pants of the CTU example cloA00023.yaml, face up, names unlisted.
path_c: a.png
shape: flat
type: pants
node_names: [left-leg-outer, left-leg-inner, crotch, right-leg-inner, rigth-leg-outer, top-right, top-left]
poly_c: [[788.9, 65.96], [875.2, 124.3], [497.2, 627.9], [1132.7, 465.6], [1172.0, 570.9], [344.9, 936.2], [171.1, 668.5]]
moves:
- {from: 1, to: 3}

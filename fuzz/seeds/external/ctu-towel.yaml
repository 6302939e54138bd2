path_c: "a.png"
type: towel
node_names:
  - top-left
  - [top-right]
  - bottom-rigth
  - bottom-left
poly_c:
  - [1.0, 0.5]
  - [5.0, 1.0]
  - [5.5, 3.5]
  - [0.5, 3.0]

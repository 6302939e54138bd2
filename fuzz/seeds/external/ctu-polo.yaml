path_c: a.png
path_d: cloD01158.png
facing: front
shape: wrinkled
type: polo
node_names:
- [bottom-left]
- [bottom-right]
- [right-armpit]
- [right-sleave-inner]
- [right-sleave-outer]
- [right-shoulder]
- [neckline-right]
- [collar-rigth]
- [collar-left]
- [neckline-left]
- [left-shoulder]
- [left-sleave-outer]
- [left-sleave-inner]
- [left-armpit]
poly_c:
- [800.3, 875.3]
- [526.3, 636.8]
- [679.8, 345.0]
- [678.6, 337.4]
- [616.4, 183.9]
- [830.8, 133.2]
- [948.8, 190.3]
- [998.2, 173.8]
- [1116.2, 294.3]
- [1099.7, 336.2]
- [1159.4, 459.2]
- [1210.1, 629.2]
- [1056.6, 644.4]
- [1013.5, 595.0]
moves: []

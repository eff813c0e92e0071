NAME : square5
COMMENT : five cities, four on a 10 x 10 square and one in the middle; optimum 10+10+10+2*7.07 -> 44 (EUC_2D rounding)
TYPE : TSP
DIMENSION : 5
EDGE_WEIGHT_TYPE : EUC_2D
NODE_COORD_SECTION
1 0 0
2 10 0
3 10 10
4 0 10
5 5 5

NAME :  spaced  
TYPE :  TSP (remark after the type)  
COMMENT : KEY : value with spaces, a second COMMENT, trailing blanks, " EOF" and text after it
COMMENT : 3-4-5 triangle: tour 3 + 4 + 5 = 12
DIMENSION :  3  
EDGE_WEIGHT_TYPE :  EUC_2D  
NODE_COORD_SECTION :
 1 0 0
 2 3 0
 3 3 4
 EOF
this text after EOF is not read

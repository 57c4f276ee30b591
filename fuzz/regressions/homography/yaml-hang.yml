%YAML:1.ÿÿÿ
---  cols: ÿÿ3
   dt---  cols: ÿÿ3
   dt:
Ò1to2: !!orix
   rows: 3
   cols: ÿÿ3
   dt:  :
Ò1to2: !!orix
   rows: 3
   cols: ÿÿ3
   dt:  d
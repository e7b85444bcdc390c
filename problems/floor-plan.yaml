image: floor-plan.pgm
mode: trinary
resolution: 0.05
origin:
- 0.0
- 0.0
- 0.0
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
name: floor-plan
description: 'A 30 m x 20 m office floor from pymoo_hmobbpso.importers.floor_plan():
  walls, 1 m doors, furniture, an unmapped store room (unknown); start and target
  in opposite offices.'
start:
- 2.5
- 17.0
target:
- 27.0
- 3.0

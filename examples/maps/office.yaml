# Sidecar of office.png (a floor plan drawn for these examples): the resolution and origin, read
# by eadfa whenever office.png is loaded; map_server reads the same file.
image: office.png
resolution: 0.05
origin: [0.0, 0.0, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196

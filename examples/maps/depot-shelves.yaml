# The shelf area of the Nav2 demo depot (ros-navigation/navigation2, nav2_bringup/maps/depot,
# Apache-2.0): its lower right 344 x 157 pixels, unchanged; the origin keeps the depot's frame.
image: depot-shelves.pgm
mode: trinary
resolution: 0.05
origin: [13.0, 0.0, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.25

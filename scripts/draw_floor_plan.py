#!/usr/bin/env python3
"""Draw examples/maps/floor.pgm, the example occupancy grid map (map_server format, with
examples/maps/floor.yaml beside it): a 20 x 12 m floor at 5 cm per cell, 10 cm walls, four
rooms off a corridor, and the store room's door 30 cm wide, narrower than the 0.4 m robot.
Rerun it after changing the plan below; the image is committed.

    python3 scripts/draw_floor_plan.py
"""
from pathlib import Path

RES = 0.05                      # m per cell
W, H = 20.0, 12.0               # m
FREE, WALL = 254, 0             # map_server: 254 free, 0 occupied

# walls as (x0, y0, x1, y1) in metres, then doors cut out of them
WALLS = [(0, 0, 20, 0.1), (0, 11.9, 20, 12), (0, 0, 0.1, 12), (19.9, 0, 20, 12),   # outer walls
         (0, 4.9, 20, 5.0), (0, 7.0, 20, 7.1),                                       # corridor y 5..7
         (6.0, 0, 6.1, 4.9), (13.0, 0, 13.1, 4.9),                                  # south rooms
         (10.0, 7.1, 10.1, 12)]                                                     # north rooms
DOORS = [(2.5, 4.8, 3.5, 5.1),     # office (south-west), 1 m
         (9.0, 4.8, 10.0, 5.1),    # lab (south, middle), 1 m
         (16.35, 4.8, 16.65, 5.1), # store (south-east), 0.3 m: narrower than the robot
         (4.0, 6.9, 5.0, 7.2),     # kitchen (north-west), 1 m
         (14.0, 6.9, 15.0, 7.2)]   # meeting room (north-east), 1 m


def main() -> None:
    cols, rows = round(W / RES), round(H / RES)
    image = [[FREE] * cols for _ in range(rows)]

    def paint(box, value):
        x0, y0, x1, y1 = box
        for r in range(rows):
            y = (rows - 1 - r + 0.5) * RES          # image row 0 is the top
            if y0 <= y <= y1:
                for c in range(cols):
                    if x0 <= (c + 0.5) * RES <= x1:
                        image[r][c] = value

    for wall in WALLS:
        paint(wall, WALL)
    for door in DOORS:
        paint(door, FREE)
    out = Path(__file__).resolve().parents[1] / "examples" / "maps" / "floor.pgm"
    out.write_bytes(f"P5\n# mvltl example floor plan (scripts/draw_floor_plan.py)\n{cols} {rows}\n255\n".encode()
                    + bytes(v for row in image for v in row))
    print(f"wrote {out} ({cols} x {rows} cells)")


if __name__ == "__main__":
    main()

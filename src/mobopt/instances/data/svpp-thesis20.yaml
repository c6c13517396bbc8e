problem: svpp
name: svpp-thesis20
description: 'the thesis''s setting: n = 20 on 200 m x 200 m, v = 3 m/s, u_M = 1 rad/s, 0.02 MB per sensor'
best_known: {objective: 654.050382, source: 'exact (mobopt MILP over every leg route, proven in 762 s on a loaded machine; 78 s with one leg per direction pair)', slow: true}
speed: 3.0
max_turn_rate: 1.0
sensors:
- {id: 0, x: 57.335, y: 92.462}
- {id: 1, x: 26.614, y: 104.386, data: 0.02}
- {id: 2, x: 93.782, y: 122.832, data: 0.02}
- {id: 3, x: 139.274, y: 121.916, data: 0.02}
- {id: 4, x: 93.681, y: 60.643, data: 0.02}
- {id: 5, x: 31.084, y: 76.443, data: 0.02}
- {id: 6, x: 53.289, y: 122.545, data: 0.02}
- {id: 7, x: 137.744, y: 139.555, data: 0.02}
- {id: 8, x: 106.984, y: 45.906, data: 0.02}
- {id: 9, x: 86.583, y: 125.941, data: 0.02}
- {id: 10, x: 138.3, y: 21.502, data: 0.02}
- {id: 11, x: 10.74, y: 50.439, data: 0.02}
- {id: 12, x: 66.438, y: 114.583, data: 0.02}
- {id: 13, x: 41.572, y: 105.705, data: 0.02}
- {id: 14, x: 72.112, y: 72.721, data: 0.02}
- {id: 15, x: 121.418, y: 57.272, data: 0.02}
- {id: 16, x: 33.031, y: 93.277, data: 0.02}
- {id: 17, x: 35.924, y: 99.427, data: 0.02}
- {id: 18, x: 16.701, y: 6.256, data: 0.02}
- {id: 19, x: 106.113, y: 79.134, data: 0.02}
start: periodic

robot: {a: 0.2, phi: [0.4, 0.3, 0, 1, 0, 1], saturation: {u_max: 1, w_max: 2}}
reference: {type: lemniscate, center: [0, 0], radius: 5, rate: 0.05, d1: 2, d2: 2, beta: 1.0, theta: 0.5}
initial:
  - {x: 1, y: 2, psi: 0}
  - {x: 0, y: 0, psi: 0, u: 0.1}
  - {x: 2, y: 0, psi: 0, w: 0.2}
simulation: {duration: 10, sample_time: 0.05, rtol: 1e-6}
disturbance: {time: 5, factor: [2, 2, 1, 1, 1, 1]}
controller: {name: smc-smcv, gains: {kV: [1, 2], switch: tanh}}

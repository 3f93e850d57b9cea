phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
std_error: [0.0011, 0.0009, null, 0.0012, null, 0.0010]
covariance:
  - [1e-6, 0, 0, 0, 0, 0]
  - [0, 1e-6, 0, 0, 0, 0]
  - [0, 0, 0, 0, 0, 0]
  - [0, 0, 0, 1e-6, 0, 0]
  - [0, 0, 0, 0, 0, 0]
  - [0, 0, 0, 0, 0, 1e-6]
unidentifiable: [phi3, phi5]
fixed: []
source: {files: [run1.csv], method: output-error, samples: 6001, loss: none}

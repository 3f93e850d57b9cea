# paper-exp1/ â€” Experiment 1 of Camino et al. 2024 (Section 4.1): pat# paper-exp1 â€” EÉpeance, 50 s, continux6 diagonal); switch_width = 0.05.
robot:
  a: 0.2
  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
reference:
  type:l. 2024 (Section 4.1)ú pat# paper-exp1 â€” EÉpeance, 50:ous m 2.0od

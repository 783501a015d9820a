# Fixed-wing aircraft (paper Sec. II-B; docs/model.md "Aircraft").
count: 2
speed_m_s: 20.0
gravity_m_s2: 9.81
altitude_m: 200.0
bank_step_deg: 5.0           # each action changes the bank by -/+ this
bank_limit_deg: 50.0
integration_dt_s: 0.1        # Euler step
decision_dt_s: 0.5           # the reference's rate (the paper's text says 10 Hz: 0.1)
start_distance_min_m: 150.0  # start: U(min, max) from the fire centre, uniform bearing and heading
start_distance_max_m: 300.0

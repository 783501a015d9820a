# Per-cell EKF (paper Sec. IV; docs/model.md "EKF belief"). Paper form by default.
q: 0.01                 # process noise variance (reference; the paper gives none)
r: 0.25                 # observation noise variance (reference)
sigma0: 0.1             # initial variance (reference: 0.01)
mu0: 0.0                # initial mean
mu0_start_block: 0.0    # initial mean on the 5 x 5 start block (reference: 1)
innovation: indicator   # indicator: y - 1{mu_bar > 0.5} (paper); mean: y - mu_bar (reference)
clip: false             # clip mu to [0, 1] (reference: true)
threshold: 0.5          # belief = mu > threshold (reference: 0.6)

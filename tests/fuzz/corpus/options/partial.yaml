aggregation:
  top_k: 3
refine_at_end: true
refine:
  huber_rotation: 0.1

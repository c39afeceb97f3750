# Fixture: broken YAML (an unclosed flow sequence).
plant:
  A: [[1.0, 0.5], [-0.5, -0.2]
  b: [0.5, 0.5]

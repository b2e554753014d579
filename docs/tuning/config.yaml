budgets:
- 1000
- 5000
families:
- CMA-ES
- DE
- REFINE
- GR-AM
- SA
- GA
- REF-GA
finalists: 8
screen_seeds: 1
seeds: 3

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
seeds: 3

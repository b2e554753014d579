"""The studies: the paper's designs (Tables 2-4), their ANOVA and report, the ablation."""

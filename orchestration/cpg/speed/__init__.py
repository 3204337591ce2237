"""The speed commanded by omega and mu (paper sections 2.7, 3.3; docs/cpg.md): a model's measured speed map
(`speed_map`), the speed transition study and its scenario on another model (`transition`), the modulability
optimization's best design shipped as a model (`speed_model`), a speed study's CONFIG moved onto a model rebuilt on
another FBL base (`rebase`) and how a stance pattern lands at another omega (`push_off`)."""

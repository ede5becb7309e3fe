"""Where the Jacobian loses rank: wrist proof, decoupling, factored determinant, naming, verification."""

"""Planning: disambiguation, interpretation, the Markov-logic plan model, executability, the LI baseline."""

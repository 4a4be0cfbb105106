"""Baseline agents for mo-lcs-envs (MOXCS, ParetoXCS, Pareto Q-learning, XCS, Q-learning).

The agents see only the Gymnasium API (spaces, ``reset``, ``step``) and the reward dimension; this
package never imports :mod:`mo_lcs_envs`. The agents themselves arrive with their own issues; this
package exists now so that the distribution layout is final from the first release.
"""

__all__: list[str] = []

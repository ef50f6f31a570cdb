"""The Lagrangian moving-mesh solver of Hutter, Savage & Nohguchi (1989), Eqs. (6)-(13).

``lagrangian.solve(scene, cells)`` follows the released pile with ``cells`` cells whose boundaries move
with the material; it imports the shared core :mod:`savage_hutter` and nothing of the Eulerian solver.
"""

from __future__ import annotations

import savage_hutter as sh

from . import moving_mesh

__all__ = ["solve"]


def solve(scene, cells: int, t_end: float | None = None, output_times=None, mu: float = 0.02,
          cfl: float = 0.5, viscosity: str = "explicit", progress: bool = False,
          viscosity_form: str = "paper", pressure_form: str | None = None, k_form: str | None = None,
          shock_viscosity: float | None = None, friction_form: str | None = None, top: str = "open",
          drag_form: str | None = None) -> sh.Result:
    """Solve Eqs. (2)-(3) of HSN89 with the paper's Lagrangian moving-mesh scheme, Eqs. (6)-(13).

    Parameters
    ----------
    scene : savage_hutter.Scene
        The scene (``sh.load_scene(name)``); its effects (:func:`savage_hutter.build_effects`) give the
        source terms.
    cells : int
        Cells across the released pile (>= 2), of equal initial length, each with its exact initial mass.
        The mesh is not bounded by the bed: past either end it carries on along the bed's straight
        continuation at the end angle (``scene.bed.zeta`` is constant beyond the ends), where the Eulerian
        grid has a wall (the top, xi = 0) or an outlet (the lower end); ``top="wall"`` gives the mesh the wall
        too. :func:`savage_hutter.diagnostics.health` names a rear above the top or a front past the lower end.
    t_end : float, optional
        Dimensionless end time. None: ``scene.run.t_end`` if set, else run until every boundary is at
        rest (confirmed by one more step), bounded by :func:`moving_mesh.time_limit`.
    output_times : array_like, optional
        Strictly increasing output times, hit exactly (the step is shortened). Default: 101 times over
        [0, t_end], or every 0.1 until rest. When running to rest, the last output time is the stop
        time and requested times after it are dropped; with ``t_end`` given, outputs after the stop
        time hold the rest state.
    mu : float
        Artificial viscosity mu d2u/dxi2 at interior boundaries (>= 0; 0 switches it off).
    cfl : float
        Courant number in (0, 1]: dt = cfl min(dxi / (|u| + sqrt(eps K cos zeta h)), dxi_min^2 / (2 mu)).
    viscosity : {"explicit", "implicit"}
        Explicit viscosity (with its step limit) or implicit (a tridiagonal solve per step, CFL limit only).
    progress : bool
        Show a tqdm progress bar over simulated time.
    viscosity_form : {"paper", "dissipative", "dissipative_h2"}
        ``"paper"``: the paper's acceleration mu d2u/dxi2 at the interior boundaries (not dissipative
        where h varies: it can raise the mechanical energy at the margins). ``"dissipative"``: the
        divergence of the cell stresses sigma_i = mu h_i (u_{i+1} - u_i) / dl_i over the lumped nodal
        masses (none in the two margin cells), i.e. (1/h)(mu h u_xi)_xi, which conserves momentum and
        whose power is <= 0; equal to the paper's term where h and the spacing are uniform.
        ``"dissipative_h2"``: the same with sigma_i = mu h_i^2 (u_{i+1} - u_i) / dl_i in every cell
        (h in units of H), regular at the margins; equal to the paper's term where h = 1, weaker where the
        flow is thinner (coarse meshes ripple; kept for studies). Derivation and measured figures in
        :mod:`lagrangian.moving_mesh`.
    pressure_form : {None, "paper", "energy"}
        The pressure force at the interior boundaries. ``"paper"``: Eq. (11)'s difference
        ``-eps K cos zeta (h_j - h_{j-1}) / ((xi_{j+1} - xi_{j-1}) / 2)``. ``"energy"``: the dual-cell
        integral of ``-eps K cos zeta h h_xi`` over the boundary's lumped mass,
        ``-eps K cos zeta(xi_j) (h_j^2 - h_{j-1}^2) / (2 M_j)``: on a plane these forces are ``-dP/dxi`` of
        the pressure energy, so they sum to zero (momentum) and do no work in ``sum M_j u_j^2/2 + P``; the
        two differ next to the margins at first order (stress_findings.md F32). The margins are the same.
        A boundary at rest takes Eq. (11)'s difference in both (the static balance; it does no work).
        ``None`` (the default): ``"energy"`` with ``viscosity_form="dissipative"``, ``"paper"`` otherwise
        (:func:`lagrangian.moving_mesh.default_pressure_form`); ``info["pressure_form"]`` says which.
    k_form : {None, "dual", "dual_update", "dual_smooth", "dual_stop", "node"}
        K of Eq. (13) at the interior boundaries. ``"node"``: by the sign of du/dxi at the boundary, the
        central difference ``u_{j+1} - u_{j-1}``. ``"dual"`` (the paper form's default): each cell is extending or
        compressed by the sign of its own length rate ``u_{i+1} - u_i`` (exact on the moving mesh), and a
        boundary takes the mean of its two cells' K weighted by their shares of its lumped mass, the K of
        its dual cell. The two are the same wherever both cells deform alike; at a local extremum of u,
        where the central difference flips K between neighbouring boundaries (K_pass / K_act = 3.3 on
        F34's chute), the dual cell holds both. Only where the boundary flows through its dual cell
        (``u_j^2 > (xi_{j+1} - xi_{j-1}) mu cos zeta``): in a deposit's stopping phase the node K is kept.
        The margins take the margin cell's K in both; the same limit under refinement
        (:mod:`lagrangian.moving_mesh`, K of the dual cell; stress_findings.md F34). ``"dual_update"``: the
        same mean wherever the boundary is faster than the friction at rest removes in one update
        (``|u_j| > dt_prev mu cos zeta``), the node K only below (the stopping rule's scale): the dual-cell
        gate closes on a whole pile that still slides on a coarse mesh, and the node K there feeds an
        odd-even mode of u (stress_findings.md F35). ``"dual_smooth"`` (an option, session 13): ``"dual_update"``
        with each cell's K by the sign of its strain rate smoothed 1 / 2 / 1 over the cell and its two
        neighbours, so that a weak compression wave on a coarse mesh does not become an odd-even pattern of
        passive and active cells; it converges to Eq. (13) as the cells shrink (stress_findings.md F34
        session-13 addendum; not the default: it fails ``chute-box-front-wiggle``). ``"dual_stop"`` (session 15):
        ``"dual_update"``, and at a boundary whose dual cell stops (the boundary and both neighbours have flowed and
        are within ``|u| <= dt_prev mu cos zeta``) K set-valued in [K_act, K_pass] like static friction, the value
        nearest to holding it: there the velocity differences are the noise of the stopping, which the node K reads
        as compression or extension (an option: stress_findings.md F35 session-15 addendum; not the default: pluss87
        at 3200 cells does not come to rest with it). None (the default): ``"dual_update"`` with ``"dissipative"``,
        ``"dual"`` otherwise (``moving_mesh.K_FORM_DEFAULTS``; the paper's scheme is unchanged); ``info["k_form"]``
        says which.
    shock_viscosity : float, optional
        c_q >= 0 of a quadratic (von Neumann-Richtmyer) viscosity in compression, added to ``mu``'s: each
        cell carries the pressure ``q_i = c_q h_i min(u_{i+1} - u_i, 0)^2`` (0 where it extends) and
        boundary j the force ``-(q_j - q_{j-1})`` over its lumped mass. Dimensionless (q has the units of
        the earth pressure ``eps K cos zeta h^2 / 2``; ``c_q`` is the same number in dimensional units) and
        the same in meaning at every resolution: a bore is spread over a number of cells set by c_q, not
        by mu / dxi, while in smooth flow q is O(dxi^2). It conserves momentum and its power is <= 0.
        0 switches it off. None (the default): the viscosity form's value,
        ``moving_mesh.SHOCK_VISCOSITY_DEFAULTS``: 0 with ``"paper"`` (the paper's scheme), 1.0 with
        ``"dissipative"`` (0.5 in sessions 8-11: it removes the ringing of the bores where a fast rear slides
        into the pile, F34's ``chute-cap-rear-bore`` and ``profile-cap-rear-bore``, and moves pluss87's front
        by 4e-3 at 400 cells, 2e-4 at 3200; 1.0 since session 12 also the bore that runs back from a region of
        the pile that has come to rest, ``chute-box-held-middle-wiggle``), 0 with ``"dissipative_h2"``.
        Explicit (with its own step limit) in either viscosity mode. See :mod:`lagrangian.moving_mesh`, Shock
        viscosity (stress_findings.md F34).
    friction_form : {None, "node", "dual", "partly_held", "released", "swept"}
        The basal (Coulomb) friction at the boundaries. ``"node"``: ``-R sgn(u_j)`` at the boundary with the
        stopping rule (the boundary's dual cell moves as one). ``"dual"``: the same wherever u has one sign
        on the boundary's dual cell; where it changes sign inside it (u linear in each interior cell), the
        mean kinetic friction of the dual cell's material, weighted by the shares of its lumped mass: at a
        stagnation point of a spreading pile the friction of the two halves moving apart cancels instead of
        holding the whole dual cell at rest. Its power stays <= 0. Where the other boundary of a half-cell
        is no faster than friction stops in one update (a deposit's stopping noise), Coulomb's rule is
        kept. ``"partly_held"`` (an option): ``"dual"``, and at a release edge (a boundary with one neighbour
        at rest and the other moving away) the held half of its dual cell in static balance, the boundary driven
        by the moving half alone (its gravity, its kinetic friction, the pressure from the held cell's face),
        where that drives it away (stress_findings.md F36, session-11 addendum). ``"released"``: ``"partly_held"``'s
        reading only where the held region shrinks (the mover left rest beside the held boundary, the held boundary
        came to rest from the other direction, or the mover speeds up away from it), not at a stopping edge, where
        a deposit grows towards the mover (F36, session-13 addendum). ``"swept"``: ``"released"``, and at a
        boundary that reverses within the update, driven beyond its friction, where the update sweeps the
        sign change across its dual cell, the mean of the kinetic friction over the dual cell and over the
        update (F34, session-14 addendum: a pile reversing nearly as a block on a coarse mesh). None (the
        default): ``"swept"`` with ``"dissipative"`` (``"dual"`` in sessions 9-12, ``"released"`` in 13),
        ``"node"`` otherwise (``moving_mesh.FRICTION_FORM_DEFAULTS``;
        the paper's scheme is unchanged). See :mod:`lagrangian.moving_mesh`, Friction of the dual cell (stress_findings.md F34,
        session-9 addendum).
    top : {"open", "wall"}
        The bed's top, xi = 0. ``"open"`` (the default): the rear runs on above the top along the bed's
        straight continuation. ``"wall"`` (an option since session 12): a wall, as the Eulerian grid's; where
        the rear boundary is at it, a drive or a velocity into it is set to 0 and a drift past it is put back
        onto it (inelastic). Not the default: a cap's thin rear cell squeezed against the wall makes the
        explicit viscosity's step limit tiny (use ``viscosity="implicit"`` with it). See
        :mod:`lagrangian.moving_mesh`, The wall at the top (stress_findings.md F38).
    drag_form : {None, "centred", "upwind", "limited"}
        The thickness h of the drag (c/eps) u^2 / h at an interior boundary. ``"centred"``: the mass of its two
        cells over their length (the published reading). ``"upwind"``: the cell upstream by the sign of u.
        ``"limited"``: upwind at an extremum or kink of h, centred where h is monotone (the ratio theta of
        consecutive differences of h at least 1/4) and next to a margin, a van Leer blend between: where drag
        balances gravity, u = f(h) and h obeys a kinematic wave that runs downstream relative to the material,
        which the centred reading discretises dispersively (F34's drag heads, session-15 and session-16
        addenda). None (the default): ``"limited"`` in the dissipative form, ``"centred"`` in the paper form and
        ``"dissipative_h2"`` (``moving_mesh.DRAG_FORM_DEFAULTS``; the paper's scheme is
        unchanged). See :mod:`lagrangian.moving_mesh`, The drag's thickness.

    Returns
    -------
    savage_hutter.Result
        ``x`` cell centres, ``h`` cell thicknesses, ``u`` the mean of each cell's two boundary velocities;
        ``front``/``rear`` the end boundaries; ``mass`` the total volume; ``stop_time`` the rest time (or
        None); ``info`` with ``steps``, ``dt_min``/``dt_max``/``dt_mean``, ``mu``, ``cfl``, ``viscosity``,
        ``viscosity_form``, ``pressure_form``, ``k_form``, ``shock_viscosity``, ``friction_form``, ``top``,
        ``drag_form``, ``reason``, ``effects``, the boundary positions and velocities at every output (``edges``,
        ``u_edges``, shape (n_t, cells + 1)) and at the last one (``xi_boundaries``, ``u_boundaries``),
        and the boundaries' lumped masses (``nodal_masses``, cells + 1, constant in time); where the run
        ended at a fixed point of the scheme or by the end game for a creep, the largest velocity set to
        0 (``rest_residual_u``, ``rest_creep_u``; 0 otherwise) and the end game's count
        (``endgame_updates``); ``inviscid_from``, the time from which the end game ran the deposit
        without the artificial viscosity (None if it did not).
        The scheme's choices (margins, the dry-front bound, variable steps, rest) are described in
        :mod:`lagrangian.moving_mesh`.

    Raises
    ------
    savage_hutter.SolverError
        When boundaries cross (tangled mesh), a value becomes non-finite, or the step limit is reached;
        it names the time and the place.
    ValueError
        For invalid options.
    """
    return moving_mesh.solve(scene, cells, t_end=t_end, output_times=output_times, mu=mu, cfl=cfl,
                             viscosity=viscosity, progress=progress, viscosity_form=viscosity_form,
                             pressure_form=pressure_form, k_form=k_form, shock_viscosity=shock_viscosity,
                             friction_form=friction_form, top=top, drag_form=drag_form)

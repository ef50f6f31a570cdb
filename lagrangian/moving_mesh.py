"""The Lagrangian moving-mesh scheme of HSN89, Eqs. (6)-(13): set-up, time loop and output.

The released pile is cut into ``cells`` cells of equal initial length; each keeps its exact initial
mass (Eq. 6). Boundaries move with velocities staggered half a step in time (Eq. 9); thicknesses follow
from mass and length (Eq. 10); boundary velocities from the momentum balance (Eq. 11) with K by the
sign of du/dxi (Eq. 13), the core's Coulomb stopping rule, and an artificial viscosity mu d2u/dxi2 at the
interior boundaries (explicit, or implicit by a tridiagonal solve), or a dissipative form (below). The
numerical work is in :mod:`lagrangian._kernels`; this module checks the input, composes the source terms
from :func:`savage_hutter.build_effects`, drives the kernel loop between output times and builds the
:class:`savage_hutter.Result`.

Choices the paper leaves open, and why:

* **Margins.** h = 0 at the front and rear boundaries; the pressure gradient there is one-sided, from
  h = 0 at the margin to the margin cell's thickness at its centre, ``-/+ 2 h / dxi``. This is consistent
  (it tends to the margin slope of a parabolic cap at first order, so the cap converges at second order,
  with or without viscosity). A ghost cell with h = 0 mirrored across the margin (``h / dxi``) was
  measured too: it halves the margin force, and with mu = 0.02 the cap then converges to a wrong
  solution (front off by 0.05 at t = 2 for every resolution) and the pluss87 rear converges barely.
* **The wall at the top** (``top="wall"``, an option since session 12; the default ``"open"`` is the mesh
  as before, which runs on above the bed's top along its straight continuation, where the Eulerian grid has
  its wall; stress_findings.md F38). With the wall, where the rear boundary is at the top and not moving
  away, a drive or a velocity into the wall is set to 0 (its reaction, which does no work:
  :func:`lagrangian._kernels.wall_hold`), and a drift that carries the rear past it puts it back onto it,
  the rear cell's thickness following from its mass (:func:`lagrangian._kernels.wall_clip`; the impact is
  inelastic). Only a rear that comes back up to the top is touched: a pile released against the top and
  pulled away from it by gravity, as on the chutes of HSN89, runs bit for bit as without the wall. It is
  not the default: a cap's rear cell holds its thin edge (a mass that falls as cells^-2), and squeezed
  against the wall its length falls with it, and the explicit viscosity's step limit dxi^2 / (2 mu) with
  it: the hard scene ``slow_start`` reaches the step limit at 400 cells in both forms (t = 2.05, the rear
  cell 3.4e-5 long). ``viscosity="implicit"`` lifts that limit. A front past the lower end runs on either
  way (the Eulerian grid lets the mass out there).
* **Lumped masses and the energy norm.** Boundary j carries the mass of its dual cell (centre of the
  cell behind to centre of the cell ahead): half of each interior cell; a margin cell is read as the
  wedge the one-sided gradient assumes (h = 0 at the margin), whose outer half holds a quarter of its
  mass, so ``M_0 = m_0/4``, ``M_1 = 3 m_0/4 + m_1/2``, and the same at the front
  (:func:`lagrangian._kernels.nodal_masses_np`, reported in ``info["nodal_masses"]``). These weights
  are forced by the margin closure: the one-sided acceleration ``2 beta h/dxi`` times ``m/4`` is
  ``beta h^2/2``, exactly ``-dP/dxi_margin`` of the margin cell's pressure energy ``P = beta m h/2``,
  so the margins do no spurious work in ``sum M_j u_j^2/2 + P`` (the summation-by-parts view: a
  boundary closure fixes the boundary weights of the norm in which the scheme conserves energy;
  Kreiss & Scherer 1974, Strand 1994, J. Comput. Phys. 110). With the mass m/2 the same force did twice
  the work P pays and injected up to ``beta m h(0)/2`` per margin: O(dx^3) at a smooth margin, first
  order where the release has a step (a box slumping on a plane that holds it: 5-24 % of the energy
  released at 18-192 cells, stress_findings.md F19; 0 with m/4). The interior forces are ``-dP/dxi``
  to second order where h is smooth (exactly on a uniform mesh, except ``beta (h_0 - h_1) h_0/4`` next
  to a margin; see **Pressure force**). The masses enter the dynamics only through the dissipative
  viscosity forms (their stress divergence is divided by ``M_j``, so they dissipate in this norm) and the
  ``"energy"`` pressure form; the paper's forms, the default, do not use them. The stress suite's
  energy functional takes them from the result.
* **Pressure force** (``pressure_form``; the default, ``None``, is :func:`default_pressure_form`:
  ``"energy"`` with ``viscosity_form="dissipative"`` since session 8, ``"paper"`` otherwise; the session-8
  paragraph at the end of this item). ``"paper"`` is Eq. (11)'s difference at the
  interior boundaries, ``-beta K (h_j - h_{j-1}) / ((xi_{j+1} - xi_{j-1}) / 2)``. With the lumped masses its
  force ``M_j a_j`` is not ``-dP/dxi_j`` next to a margin: on a uniform mesh it leaves
  ``beta (h_0 - h_1) h_0 / 4`` at boundary 1 and the mirror image at boundary n-1 (``M_1 = 3 m_0/4 + m_1/2``
  against the ``(m_0 + m_1)/2`` the difference implies), so the pressure forces, internal forces, do not
  sum to zero and do work on a pile that moves. Where a margin is a step or steep (a box released, a
  front) that is first order: it is F32's energy (stress_findings.md; a frictionless box through a
  valley, K = 1, the dissipative viscosity: the corrected energy rises by ~0.21/cells of the energy in
  motion, against the stress suite's 0.2/cells; measured with the scheme's own kinetic energy and forces
  over a step-by-step run at 16 cells: of a rise of 1.36e-2, +1.50e-2 is this work, 1.46e-2 of it at
  boundaries 1 and n-1; the dry-front bound adds +3.2e-3, the viscosity takes -6.5e-3, and +1.8e-3 is the
  gravity at the boundaries against the potential energy at the cell centres, a bounded difference of
  two functionals, O(m_0 dl_0)). ``"energy"``: the dual-cell integral of Eq. (3)'s ``-beta h h_xi`` over
  the lumped mass, ``-K beta(xi_j) (h_j^2 - h_{j-1}^2) / (2 M_j)`` (h = 0 beyond the margins, so the
  margins are the one-sided ``-/+ 2 h / dxi`` as before). On a plane it is exactly ``-dP/dxi_j / M_j``: the
  forces sum to zero and do no work in ``sum M_j u_j^2/2 + P``; on a curved bed the remainder is the
  curved-bed work W of the energy budget (beta frozen at the boundary, its advection in P), and the two
  forms are the same to second order where h is smooth. F32 with it: 2.03e-2 / 7.5e-3 / 2.0e-3 / 2.6e-4 of
  the energy in motion at 8 / 16 / 32 / 64 cells (paper pressure 2.68e-2 / 1.33e-2 / 6.9e-3 / 2.0e-3). The
  price is local accuracy next to a margin: on a wedge margin (h linear from 0) boundary 1 gets the exact
  force but ``M_1`` is 9/8 of its dual cell's mass, so its acceleration is 8/9 of the exact one, where
  Eq. (11) gives it exactly; the margin cell's lumping cannot make both exact. So a deposit's balance at
  boundary 1 is not the centred difference's: pluss87 at 32 cells with the dissipative viscosity comes
  to rest held by the scheme but not by the stress suite's equilibrium invariant (its centred difference
  exceeds friction by 7.3e-3 at the rear margin's interface; the paper pressure leaves it held by
  1.5e-3). (Session 7; that is why it was not made a default then: stress_findings.md F32 addendum.) pluss87,
  front / rear / stop (measured with ``k_form="node"``, before F34), paper viscosity, 100 / 200 / 400
  cells: ``"paper"`` 11.4370 / 7.3058 / 10.389,
  11.4274 / 7.3240 / 10.395, 11.4224 / 7.3345 / 10.401; ``"energy"`` 11.4218 / 7.2592 / 10.367, 11.4224 /
  7.3103 / 10.383, 11.4197 / 7.3327 / 10.393 (the same limit). With ``"dissipative"``: 100 cells 11.2798 /
  7.5790 / 8.978 -> 11.2782 / 7.5686 / 8.956; 200 cells 11.2375 / 7.5846 / 22.45 -> 11.2476 / 7.5784 /
  8.99; 400 cells 11.2254 / 7.5881 / 48.9 -> 11.2349 / 7.5838 / 118.5 (the deposit's creep, **Rest**).
  *Session 8: the static balance, and the default.* A boundary at rest (``u_j = 0`` at the old half
  step) takes Eq. (11)'s difference in the ``"energy"`` form too: that is the static balance the stopping
  rule and the end game test (``|a| <= R``), the locally exact one at boundary 1, and the stress suite's
  equilibrium invariant is the same centred difference. A force on a boundary at rest does no work, so
  the energy identity of the moving pile is the same; only the first kick of a boundary released from
  rest uses Eq. (11) (O(dt^2) work). Without it, pluss87 at 32 cells (dissipative, with F34's dual K)
  ran to the time limit: boundary 1, at rest under Eq. (11) by a margin of 0.040, exceeded friction
  under the ``"energy"`` force and crept, held back by the viscosity alone (|u| 3e-14 at t = 120); with
  it the end game stops it at 16.55 and every resolution measured (16-100 cells) rests in a state the
  invariant holds (excess -3.5e-4 to -0.13). It is then the dissipative form's default: F32 passes
  (7.5e-3 of the energy in motion at 16 cells), and pluss87 front / rear / stop at 100 / 200 / 400 cells
  are 11.2552 / 7.5707 / 8.97, 11.2416 / 7.5803 / 9.00, 11.2325 / 7.5846 / 9.31 (``"paper"``: 11.2399 /
  7.5859 / 9.00, 11.2258 / 7.5872 / 31.46, 11.2221 / 7.5892 / 53.31): the front 1.0e-2 ahead at 400 cells,
  the two ladders closing, and the deposit's creep gone. ``"dissipative_h2"`` keeps ``"paper"``
  (:func:`default_pressure_form`).
* **Dry-front bound.** At a margin where the release has a step (the dam break of a box), the massless
  margin boundary is kicked by the one-sided gradient to a speed that does not converge to the exact
  2 c0 + m t (measured: the front overshoots by +0.26 at t = 4 in the limit). The margins are therefore
  bounded by the dry-front speed of the cell behind them, Ritter's ``u + 2 c`` with
  ``c = sqrt(eps K_act cos zeta h)`` (``u_F <= u_{n-1} + 2c``, ``u_R >= u_1 - 2c``). The bound never acts
  on a smooth margin (there u_F - u_{n-1} = O(dxi) while 2c = O(dxi^1/2)), and with it the dam-break
  front converges to the exact one from behind at order ~1/3 (the fan's dry front has h ~ s^2, so the
  margin cell of mass dm reaches ~dm^1/3 into it). This is an addition to the paper's scheme.
* **Curvature load per dual cell.** lambda kappa (piecewise constant, jumping at the start and the end
  of a circular arc) enters each boundary's friction as its average over the boundary's dual cell (the
  centre of the cell behind to the centre of the cell ahead; at a margin, the margin to the margin
  cell's centre), the control volume of its lumped mass. Sampled at the boundary, a boundary crossing
  the start of the arc got the whole centrifugal friction mu lambda kappa u^2 at once, its neighbour
  none, and h rippled behind the run-out shock in pairs of cells (F4). Longest alternation of the
  second difference of h (1 % of the peak) at 32 / 64 / 128 cells, point value -> dual-cell average:
  pluss87 6 / 5 / 5 -> 3 / 2 / 2; pluss87 with K = 1 9 / 10 / 12 -> 3 / 2 / 2 (not the K switching);
  without curvature 3 / 2 / 2 already. The average is the point value away from the break points.
* **Variable steps.** The velocity update at level n spans ``(dt_prev + dt) / 2``: the paper's
  ``u^(n+1/2) = u^(n-1/2) + dt a^n`` when dt is constant, second order when it varies; at t = 0 it is
  the half step from the initial velocities. Output times are hit exactly (the step is shortened; a
  remainder below two steps is split in two equal ones).
* **Output velocities** are synchronized to the output time by the half update ``dt_prev / 2`` of
  Eq. (11) (not stored back into the state).
* **Implicit viscosity.** The update under gravity, pressure and friction (with the stopping rule)
  comes first, then its result is diffused, ``(I - dtau mu D2) u = u*``: a state is at rest exactly when
  |a| <= R at every boundary, as in the continuum and as with the explicit viscosity.
* **K at rest.** At du/dxi = 0 Eq. (13) takes K_act (the paper's ">="). At a boundary that has moved and
  come to rest among resting neighbours (a deposit), K is set-valued in [K_act, K_pass] like static
  friction, and the value nearest to holding the boundary is taken; otherwise a deposit held by
  compression (K_pass) flips to K_act at rest, slips, and stick-slips for ever (seen on a counter-slope).
  The released pile at t = 0 has not moved, so Eq. (13)'s active state applies there, as in the
  similarity solutions.
* **K of the dual cell** (``k_form``, Eq. 13). du/dxi is constant in each cell, ``(u_{i+1} - u_i) / dl_i``
  (the cell's length rate divided by its length: exact on the moving mesh), and jumps at a boundary;
  where the two cells of a boundary deform the same way, both readings of Eq. (13) agree. Where they do
  not (a local extremum of u), ``"node"`` takes the sign of the central difference ``u_{j+1} - u_{j-1}``
  and ``"dual"`` (the paper form's default) takes each cell's K and their mean weighted by the cells'
  shares of the boundary's lumped mass, the K of the dual cell that the boundary's momentum balance integrates over
  (``(K_{j-1} w_l + K_j w_r) / (w_l + w_r)``, ``w = m/2``, ``3 m_0 / 4`` next to a margin). Why:
  the central difference flips K between neighbouring boundaries near a local extremum of u, where
  the strain is nearly 0, and with K_pass / K_act = 3.3 each flip is an O(1) jump of the pressure force
  from one boundary to the next. F34's ``chute-box-rear-wiggle`` (stress_findings.md) is that: on the
  51 deg chute the u profile has an interior extremum that travels back through the pile; as it
  crosses the stretched rear cells the node K pattern goes P A A P A ... and the rear h takes a wiggle
  whose second difference alternates over 6 cells at 16 cells. With ``"dual"``: alternation 3 / 3 / 3 /
  2 / 3 / 2 / 2 at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells (``"node"``: 4 / 4 / 6 / 2 / 3 / 2 / 2). The
  same limit: pluss87 front at rest, paper viscosity, 25 / 50 / 100 / 200 / 400 / 800 cells: ``"node"``
  11.4108 / 11.4414 / 11.4370 / 11.4274 / 11.4224 / 11.4177, ``"dual"`` 11.3487 / 11.4056 / 11.4278 /
  11.4202 / 11.4185 / 11.4166 (the difference falls from 9.1e-3 at 100 cells to 1.1e-3 at 800; the
  harness's Richardson front 3.4252 -> 3.4254 m, +/- 0.2 mm); rear 7.3058 / 7.3240 / 7.3345 / 7.3375 ->
  7.3097 / 7.3259 / 7.3351 / 7.3377 at 100-800; stop time the same to 1e-4. ``"dissipative"``: front
  11.2798 / 11.2375 / 11.2254 -> 11.2399 / 11.2258 / 11.2221 at 100 / 200 / 400 (stop 8.98 / 22.45 /
  48.9 -> 9.00 / 31.46 / 53.31, the deposit's creep). **Only where the boundary flows through its dual
  cell**, ``u_j^2 > 2 L_j mu cos zeta_j`` (L_j the dual cell's length, mu cos zeta the friction at rest:
  it would not stop within its dual cell); elsewhere the node K. In a deposit's stopping phase the
  cells' strains are the noise of the stopping, not a resolved deformation (the reasoning of KT's K
  rule, stress_findings.md F12), and the dual mean there, less than K_pass where two cells disagree,
  let the compression that holds a deposit on a counter-slope slip: without the gate counter_slope
  (tests/stress/scenes.py) rested at t = 97.0 (the end game) at 100 cells and not by the time limit at
  200 and 400 cells (max |u| 1.8e-4, 5.4e-5; ``"dissipative"`` 125.0 / not / not), with it at 13.31 /
  13.28 / 13.26 (``"node"`` 13.31 / 13.27 / 13.26; ``"dissipative"`` 13.33 / 18.01 / 18.84 by the end
  game, against 13.30 / 13.32 / 13.34). On F34's chute and pluss87 (paper form) the gate changes nothing
  measurable (the fronts and rears above hold with it). Figures elsewhere in this docstring that predate
  the option (session 7) are with ``"node"``.
  *The update gate* (``"dual_update"``, session 10, the dissipative form's default, :data:`K_FORM_DEFAULTS`;
  the paper's scheme and ``"dissipative_h2"`` keep ``"dual"``): the dual mean wherever the boundary is faster
  than the friction at rest removes in one update, ``|u_j| > dt_prev mu cos zeta_j``, the node K below.
  The stopping phase in which the strains are noise is the stopping rule's: it sets to 0 a velocity below
  ``dtau R`` and so leaves strains of that size. The dual-cell gate asks instead whether the boundary would
  stop within its dual cell, a velocity ``sqrt(2 L_j mu cos zeta)`` that on a coarse mesh is that of a pile
  still sliding. In stress_findings.md F35, on the fuzz's ``arc-cap-rest-wiggle`` at 17 cells, it is 0.38
  for a cap that decelerates on the arc at 0.4 -> 0.2. From t = 10.5 every boundary has the node K. At the
  rear the pressure force (0.15) outweighs the net drive (0.02). An odd-even mode of u there makes the
  central difference alternate P / A between neighbouring boundaries, since ``u_{j+1} - u_{j-1}`` skips the
  mode and reads its gradient. The larger K brakes the slower parity more, so the mode grows (0.004 ->
  0.043 in u over four steps) and h alternates over 6 cells. With the update gate: alternation 0 / 0 / 2 /
  2 / 2 / 0 / 0 at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells (``"dual"`` 2 / 4 / 4 / 3 / 5 / 3 / 0, 6 at 17);
  ``arc-cap-valley-wiggle`` 0 / 2 / 2 / 4 / 3 / 2 / 0 (``"dual"`` 0 / 3 / 6 / 4 / 4 / 6 / 3). The update
  gate still closes in a deposit's stopping phase, and counter_slope (``"dissipative"``) rests at 13.28 /
  13.28 / 13.28 at 100 / 200 / 400 cells (``"dual"`` 13.34 / 13.30 / 13.32). With no gate it does not rest
  by the time limit at 200 and 400 cells (max |u| 4.0e-4, 9.6e-5; at 100 cells 116.7), as in session 7.
  slow_start rests at 39.94 / 38.62 / 36.64 at 100 / 200 / 400 cells (``"dual"`` 39.94 / 38.62 / 36.63).
  pluss87 front at rest, 100 / 200 cells explicit: 11.2633 / 11.2508 -> 11.2644 / 11.2515. Implicit, 400 /
  800 / 1600 cells: 11.2338 / 11.2287 / 11.2257 -> 11.2344 / 11.2290 / 11.2257, a shift of 1.1e-3 / 7.0e-4 /
  6.7e-4 / 2.9e-4 / 1.8e-5 from 100 to 1600 cells. The rear moves by less than 1.5e-5 and the stop times
  are the same.
  *The smoothed strain rate* (``"dual_smooth"``, session 13, an option of the dissipative form, not its
  default): the update gate, and each cell's K by the sign of its strain rate smoothed 1 / 2 / 1 over the cell
  and its two neighbours, ``e_{i-1} + 2 e_i + e_{i+1}`` (``e = du / dl``; beyond a margin cell the cell
  itself; :func:`lagrangian._kernels.smoothed_strain_rates_np`). Why: with K_pass / K_act of 10-15 (phi
  32-37 deg, delta 4-7 deg) a weak compression wave through a pile that the drag or the friction holds near
  a terminal speed (strains of 0.005-0.02 per cell) becomes on a coarse mesh an odd-even pattern of passive
  and active cells (stress_findings.md, the session-12 lag13 addendum), and h follows it. The smoothing
  removes the odd-even part of the strain before Eq. (13) reads its sign; where the strain rate is smooth
  it is Eq. (13) (the sign changes at most one cell away), so it converges to Eq. (13) as the cells shrink.
  It passes ``chute-cap-runout-drag-wiggle-20``, ``profile-box-runout-k-wiggle`` and
  ``plane-box-slump-held-wiggle`` at every one of 8-48 cells. Not the default: it fails
  ``chute-box-front-wiggle`` at 16 and 17 cells (a chain that takes in a kink of 1.6 % where the default's is
  0.6 %, under the fuzz's 1 % threshold, beside F34's drag head) and ``chute-profile-held-rear-bore`` at
  19-24 (next to the bore, the neighbour's compression reads an extending cell passive, and the held middle
  keeps an odd-even imprint); stress_findings.md F34 session-13 addendum.
  *The stopping dual cell* (``"dual_stop"``, session 15, an option of the dissipative form, not its default): the
  update gate, and at a boundary whose dual cell stops, each of j - 1, j, j + 1 (one neighbour at a margin) having
  flowed (``FLOWED``: stopping, not starting from rest) and within the friction at rest's stop in one update, ``|u|
  <= dt_prev mu cos zeta_j``, K set-valued in [K_act, K_pass] like static friction: the value nearest to holding the
  boundary, the rule of a boundary at rest among resting neighbours above (Rest). Below the update gate the velocity
  differences are the noise of the stopping (the stopping rule leaves strains of size ``dtau R``), and the node K
  reads their signs as compression or extension. Why: in ``plane-box-slump-stop-wiggle`` (eps 0.5, delta 15, phi 30:
  K_pass / K_act = 5.9) the front half of a box that friction stops creeps to rest at u ~ 1e-3 (16 cells, the drive
  with K_act 0.255 against R = 0.267). At t = 4.13 boundary 11 reads ``u_12 - u_10 = -6e-4`` as compression: K_pass,
  a drive of 1.07. It restarts, the next boundaries follow one by one as they stop, and the pile slumps again and
  creeps on past t = 12 with a grid-scale pattern of u and h, where 64-144 cells rest at t ~ 4.5-5. With the
  set-valued K the coarse runs rest at t ~ 5 too, and the alternation is 2 2 2 2 2 2 2 3 2 2 2 2 2 2 0 2 at 8 / 12 /
  14 / 16-24 / 28 / 32 / 40 / 48 cells (``"dual_update"`` 5 5 3 6 6 4 5 5 5 2 4 4 5 3 0 4). The band shrinks with
  the step, so the rule converges to Eq. (13) as the cells shrink. The first update and the end game's static test
  (``dt_prev = 0``), and a dual cell where a boundary has not flowed, keep ``"dual_update"``: without the ``FLOWED``
  test the first updates of a pile released from rest, all slower than the band, took the set-valued K, and the
  vanishing-viscosity cap (tests/verification) converged at order 0.08 instead of 0.98 (the cap's L1 0.0393 / 0.0360
  / 0.0350 / 0.0332 at 50-400 cells). Not the default: with it pluss87 (implicit) does not come to rest at 3200
  cells by t = 120 (max |u| 2.7e-6), nor at one of 400 / 800 / 1600 cells (the slow tests); stress_findings.md F35
  session-15 addendum.
* **Friction of the dual cell** (``friction_form``; the default, None, is :data:`FRICTION_FORM_DEFAULTS`:
  ``"swept"`` with ``"dissipative"`` since session 14, ``"released"`` in session 13, ``"dual"`` before; ``"node"``
  with the paper's scheme
  and ``"dissipative_h2"``). Coulomb's
  friction is a boundary's, ``-R sgn(u_j)`` with the stopping rule (``"node"``): the boundary's dual cell
  moves, and comes to rest, as one block. Where u changes sign inside the dual cell that is not so: at a
  stagnation point of a spreading pile (u_j = 0 between half-cells moving apart) the block reading holds
  the whole dual cell by static friction while the material on its two sides slides apart (in the
  continuum only the point is at rest and the kinetic frictions of the two sides cancel), the strains of
  the two cells beside it jump, and the pattern of h this leaves stays in a spreading flow (each cell's h
  changes by its own strain, the cells lengthen, c/dl and mu/dl^2 fall). ``"dual"``: where u changes sign
  inside an interior boundary's dual cell, the boundary takes the mean kinetic friction of its dual cell's
  material, ``-R s_j`` with ``s_j`` the mean of sgn(u) weighted by the shares of the lumped mass, u linear in
  each interior cell (its strain is uniform, as for K of the dual cell): a half-cell from ``u_j`` to its
  centre's ``m`` has the mean sign ``(u_j + m) / (|u_j| + |m|)`` (:func:`lagrangian._kernels.dual_friction_sign_np`);
  that force goes into the drive and only the drag stays with the stopping rule. Everywhere else it is the
  node form bit for bit: where u has one sign on the dual cell, at a boundary at rest next to a resting
  half-cell or between two half-cells moving the same way (static friction), and where the half-cell's other
  boundary is no faster than friction stops in one update, ``|u_k| <= dt_prev R_j`` (that half is read
  with the boundary). That bound is the explicit update's: the mean sign's slope in u_j reaches
  ``4 / |u_k|``, so ``R |ds/du_j|`` exceeds ~2 / dtau below it; there, as in a deposit's stopping phase,
  whose velocities are the stopping rule's noise, Coulomb's rule and its stopping hold. (Without it the
  deposit's creep changed: pluss87 implicit, dissipative, rear at 400 / 800 / 1600 cells 7.5809 / 7.5863 /
  7.5884 -> 7.5734 / 7.5552 / 7.5535, the stop at 400 cells 9.65 -> 10.05.) The half-cells in the margin
  cells move with the boundary (the wedge reading; with its weights 1/4, 3/4 the mean could do positive
  work). Power: each interior cell's two halves share the centre velocity and the weight, so
  ``sum_j M_j u_j s_j >= 0`` and the friction's power stays <= 0 (unit-tested on random states). It changes
  only the boundaries whose dual cell holds a sign change of u (one or two per stagnation point), so the
  limit under refinement is the same. Measured (session 9, stress_findings.md F34 session-9 addendum), the
  fuzz's alternation at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells: ``plane-cap-spread-wiggle`` with a constant
  friction of 3.75 deg, dissipative: node 5 / 8 / 7 / 6 / 4 / 3 / 2 (failing at 10-18 and 20 cells), dual
  4 / 4 / 4 / 4 / 4 / 3 / 2 (every invariant at 8-24, 28, 32, 40, 48 cells); the regression itself (variable
  friction): node 4 / 5 / 6 / 5 / 5 / 3 / 2 (failing at 9, 16, 17), dual 2 / 5 / 6 / 5 / 4 / 3 / 2 (failing
  at 16: the held region that grows by whole dual cells, open). The paper's scheme with ``"dual"``: 3 / 3 /
  5 / 5 / 5 / 3 / 2 and 4 / 6 / 4 / 4 / 4 / 2 / 2; its default stays ``"node"``. pluss87 (dissipative) is the
  same bit for bit with either: explicit, 100 / 200 cells, front 11.2633 / 11.2508, rear 7.5706 / 7.5792,
  stop 8.979 / 8.992, steps 2778 / 12716; implicit, 400 cells, 11.2338 / 7.5809 / 9.647 / 8507 steps. The
  time step plays no part in the mechanism (the node form's figures are the same with cfl 0.25 and 0.125).
* **The partly held dual cell** (``friction_form="partly_held"``, an option, not a default: ``"dual"`` and the
  release edge; session 11, stress_findings.md F36 session-11 addendum). Where a held region shrinks, its edge (the release edge)
  moves through the material continuously; on the mesh a boundary is released when its drive exceeds R,
  and that drive's pressure is the central difference of the two cells' means. At the edge the continuum h
  has a kink: the held cell is a frozen wedge rising (or falling) to the edge, the cell beyond drains. The
  mean of the held cell lies half a cell of wedge below its value at the edge, so the coarse pressure holds
  the boundary until the draining cell's mean has fallen to the held cell's mean: the release comes late
  (F36's ``plane-cap-rear-rest-chain``, 16 cells: boundary 5 at t = 3.84 against 3.1 in the 144-cell
  solution at the same material point, 4 at 6.7 against 5.6, 3 after 12 against 10; at x_5 the fine
  pressure falls from -0.21 to 0 within 0.36, the coarse one from -0.19 at 2.52 to 0 at 3.84), each late
  release drains the cell ahead too long and holds the one behind too long, and h keeps the zigzag. The
  release edge is where the held region cannot hold the material beyond it: a granular pile carries no
  tension, so static friction on the held side does not hold back material that its own forces drive away;
  only where the material beyond is driven into the held side does the dual cell act as one block. So at a
  **release edge**, an interior boundary j (2 <= j <= n-2) whose neighbour on one side is at rest (the cell
  there is held) and whose other neighbour moves away from it, j at rest or moving with it
  (:func:`lagrangian._kernels.release_edge_np`), the dual cell is read as two halves: the held half is in
  static balance (its gravity and the pressure between the held cell's centre and the face x_j, within its
  static friction ``w_h R``); the face thickness is the held cell's h extrapolated to x_j along the slope
  from its other neighbour (the frozen wedge; :func:`lagrangian._kernels.face_thickness_np`, not limited:
  the peak at the edge is the physical profile, and a limiter to the two cells' range took the gain away);
  the boundary then feels the moving half alone, over its lumped mass M_j: that half's gravity, its kinetic
  friction ``w_m R`` (the resistance, with the stopping rule), the pressure between the face and the moving
  cell's centre (in the pressure form of the boundary: Eq. (11)'s difference at rest, the energy form's
  ``(h_m^2 - h_f^2) / (2 M_j)`` in motion), and the viscous and shock terms as they are. That reading is
  taken only where it drives j away from the held cell beyond ``w_m R``; elsewhere, and wherever the held
  half cannot be held, the forces are ``"dual"``'s bit for bit. A deposit at rest is unchanged (no
  neighbour moves), and so is the end game's static test. Where the moving neighbour decelerates towards
  rest (a deposit forming from behind), the reading does not drive j away and the edge keeps its full
  friction: taken also there, it halved the friction of the boundary about to stop, the edge boundaries
  stopped in pairs, and ``chute-cap-runout-wiggle`` failed at 17 cells (alternation 6; 3 without it). The
  reading is not a potential force: where it acts the pressure forces do not sum to ``-dP/dxi`` (the held
  half's pressure is balanced by its friction, not by the moving half); the fuzz's energy bound holds on
  every regression scene at 16-24 cells. Measured (session 11), the fuzz's alternation, dissipative form, at
  8 / 12 / 16 / 17 / 18 / 19 / 20 / 21 / 22 / 23 / 24 / 32 / 48 cells, ``"dual"`` -> ``"partly_held"``:
  ``plane-cap-held-between-movers`` 4 / 4 / 6 / 6 / 6 / 6 / 6 / 8 / 8 / 8 / 8 / 6 / 4 -> 4 / 6 / 4 / 4 / 6 / 5 /
  4 / 4 / 6 / 6 / 4 / 4 / 3; ``plane-cap-rear-rest-chain`` 4 / 5 / 7 / 7 / 7 / 8 / 6 / 6 / 5 / 5 / 5 / 4 / 2 -> 4 /
  5 / 5 / 6 / 4 / 4 / 4 / 6 / 6 / 6 / 4 / 4 / 2; ``plane-cap-spread-wiggle`` 2 / 5 / 6 / 5 / 5 / 5 / 5 / 5 / 5 /
  5 / 4 / 3 / 2 -> 2 / 3 / 4 / 4 / 3 / 4 / 4 / 4 / 3 / 4 / 4 / 2 / 2; ``plane-cap-spread-375`` 4 at 8-24 (5 at
  19) / 3 / 2 -> 2-4 / 3 / 2. The paper's scheme with it (not its default): held-between-movers 5 / 6 / 6 / 6 / 6 /
  7 / 6 / 8 / 8 / 8 / 6 / 7 / 4 -> 4 / 6 / 6 / 4 / 6 / 4 / 6 / 4 / 4 / 4 / 4 / 4 / 3, rear-rest-chain 6 / 7 / 7 / 7
  / 7 / 7 / 7 / 7 / 7 / 5 / 5 / 4 / 3 -> 5 / 5 / 4 / 6 / 5 / 6 / 5 / 4 / 4 / 4 / 6 / 4 / 2, spread-375 5 / 8 / 7 /
  6 / 7 / 7 / 6 / 6 / 5 / 5 / 5 / 3 / 2 -> 4 / 6 / 4 / 4 / 4 / 4 / 4 / 3 / 4 / 4 / 2 / 2 / 2. What is left is the
  stopping edge: in held-between-movers boundary 3 (16 cells) reverses at t = 6.3 and moves on at 0.02-0.03
  until 8.5 where the 144-cell solution holds the same material point from 6.5 (there the material just
  behind it turns first and compresses against it, K_pass; the coarse cell behind still extends as a whole).
  **Why it is not the default**: a fuzz campaign with it (seed 1203, after 435 runs) found a cap on the 5 deg
  plane that friction holds (delta 7.5, eps 0.3) whose front creeps to rest: the face extrapolated through the
  cap's top drives the edge boundary on (a stopping edge read as a release edge: the boundary moving at 0.005
  behind one at 0.018, its ``"dual"`` drive 0.097 against R = 0.131, the moving half's 0.077 against 0.069),
  the edge stick-slips, and h alternates over 6 cells at 16 cells (2 / 4 / 6 / 4 / 4 / 5 / 5 / 4 / 4 / 3 / 2 /
  2 / 0 at 8 / 12 / 16-24 / 32 / 48; ``"dual"`` 3 / 3 / 3 / 3 / 3 / 3 / 2 / 2 / 2 / 2 / 2 / 2 / 0). A gate on the
  material beyond accelerating away cures that cap and breaks ``plane-cap-rear-rest-chain`` (7 at 16 cells,
  failing at 16 and 19-24): the release edge keeps moving back while the material ahead decelerates. The
  paper's scheme keeps ``"node"``; ``test_partly_held_dual_cell_option`` holds these figures.
  *Session 12* (c_q = 1.0, **Shock viscosity**): that cap passes with ``"partly_held"`` at 16-24 cells (4 / 4 / 4 /
  5 / 5 / 4 / 4 / 3 / 2), and ``plane-cap-spread-wiggle`` and ``plane-cap-spread-eps05`` pass with it at 16-24,
  but a campaign with it as the default (seed 1346, after 410 runs) found a box on the 5 deg plane, friction 0
  deg at the front to 15 at the rear, eps 0.3, that ``"dual"`` passes (2 at 8-24, 0 at 32 / 48) and
  ``"partly_held"`` fails at 12-32 cells (4 / 6 / 6 5 7 5 6 6 6 8 7 / 6 / 3 at 8 / 12 / 16-24 / 32 / 48), so it
  stays an option.
* **The partly held dual cell where the held region shrinks** (``friction_form="released"``, the default with
  ``"dissipative"`` since session 13; stress_findings.md F36 session-13 addendum). ``"partly_held"``'s reading,
  taken only at a release edge where the held region is not growing towards the mover. Both campaign finds
  against ``"partly_held"`` are stopping edges: the held region grows forwards, a deposit forming from behind
  (the box of seed 1346: boundaries 4-12 come to rest one after the other, each from a velocity with the
  flow, while the material ahead slows down behind them). Read as a release edge, the edge boundary that has
  just stopped is driven on again; it stick-slips, boundaries stop and restart in the middle of the flow, and
  h alternates over 6-8 cells. The instantaneous drive does not tell the two edges apart (session 11: a gate on
  the material beyond accelerating away broke ``plane-cap-rear-rest-chain``), but the order of events does: at a
  stopping edge the held boundary came to rest moving with the mover, which has been moving since before it;
  at a release edge the mover left rest beside the held boundary, or the held boundary came to rest from the
  other direction (a stagnation point, the material on both sides moving away), or the mover speeds up away
  from it. That is one bit per side of each boundary, in ``moved`` above MOVED / FLOWED
  (:func:`lagrangian._kernels.update_release_flags`, after every velocity update): a moving boundary k gets
  RELEASED_BEHIND where its neighbour behind is at rest after the update and either k left rest in it, or the
  neighbour came to rest in it from ``u_{k-1} < 0``, or ``u_k`` grew in it from > 0; the bit is cleared when
  the neighbour moves or k comes to rest (RELEASED_AHEAD the mirror image). The reading at a release edge j
  needs the bit of the first mover (j where it moves, else its neighbour away from the held cell) on the held
  cell's side (:func:`lagrangian._kernels._released_from_held`); elsewhere the forces are ``"dual"``'s bit for
  bit, and a state at rest (a deposit, the end game's static test) is unchanged. Measured (session 13), the
  fuzz's alternation at 8 / 12 / 16 / 17 / 18 / 19 / 20 / 21 / 22 / 23 / 24 / 32 / 48 cells, ``"dual"`` ->
  ``"released"``: ``plane-cap-held-between-movers`` 4 4 6 6 6 6 6 8 8 8 8 6 4 -> 4 6 4 4 6 5 4 4 6 6 4 4 3;
  ``plane-cap-rear-rest-chain`` 4 5 7 7 7 8 6 6 5 5 5 4 2 -> 4 5 5 6 4 4 4 6 6 6 4 4 2 (both the same as
  ``"partly_held"``); ``plane-cap-spread-wiggle`` 2 5 6 5 5 5 5 5 5 5 4 3 2 -> 2 3 4 4 3 4 4 4 3 4 4 2 2;
  ``plane-cap-spread-eps05`` 4 4 6 6 6 6 6 4 6 6 4 3 2 -> 4 4 4 4 3 4 4 4 3 3 3 3 2; ``plane-box-slump-held-wiggle``
  4 5 7 3 6 3 5 3 4 4 4 3 2 -> 3 3 3 3 3 4 3 4 3 3 3 3 3; ``chute-profile-held-rear-bore`` 3 3 4 6 6 4 4 4 6 4 3 3 3
  -> 3 3 4 4 6 4 4 4 4 4 3 3 2; seed 1346's box 2 2 2 2 2 2 2 2 2 2 2 0 0 -> 2 2 2 3 2 2 2 3 2 2 4 0 0
  (``"partly_held"`` 4 6 6 5 7 5 6 6 6 8 7 6 3); seed 1203's creeping cap 3 3 3 3 3 3 2 2 2 2 2 2 0 -> 2 3 3 3 2 2
  2 2 2 2 2 2 0. Every other regression scene keeps its verdicts at 16-24 cells.
* **The dual cell's friction over the update** (``friction_form="swept"``, the default with ``"dissipative"``
  since session 14; stress_findings.md F34 session-14 addendum). The friction forms above read the friction at
  the start of the update and hold it for the whole update: the stopping rule's ``-R sgn`` (of the final
  direction where the boundary reverses, or a stop at exactly 0), the dual cell's mean sign. Where a pile
  reverses nearly as a block on a coarse mesh (it climbs a counter-slope and turns back: a drive of ~0.24
  against R ~ 0.03-0.05, a velocity difference of ~0.015 per cell at 18 cells) with a step as long as the
  output spacing (0.12), the sign change of u crosses about two boundaries in each update, and each boundary
  it crosses takes an impulse wrong by up to ``2 R dt`` (~0.01, comparable to the velocity differences), by the
  phase of its crossing within the step: the strains behind the sweep alternate and h alternates over 7-9
  cells (``profile-box-reversal-dual-wiggle`` and ``profile-box-climb-reversal-wiggle``; ``"node"`` passes them,
  and so does ``"released"`` with outputs every 0.06). ``"swept"`` takes, at such a boundary, the mean of
  sgn(u) over the dual cell and over the update. The dual cell is read as ``"dual"``'s (u linear from ``u_j``
  to each half-cell's centre, the margin cells' halves moving with the boundary) and moves as a block under its
  mean kinetic friction, ``dd/dt = a0 - R S(d)`` (a0 the drive without friction, S the mass-weighted mean sign
  of the dual cell shifted by d, piecewise linear in d), solved exactly over the update: the block's time to
  reach d is integrated in closed form between S's break points (:func:`lagrangian._kernels._block_time`), d
  follows by bisection, and the mean sign over the update is ``s = (a0 - d / dtau) / R``
  (:func:`lagrangian._kernels._swept_friction_sign`). For a point it is
  the exact update through a reversal (``physics.coulomb_update_exact``, F25). dtau is read as the previous
  step (the update's is known only after the forces). It is taken only where the drive exceeds R (a dual cell
  that friction holds keeps static friction and the stopping rule), where the boundary moves and reverses
  within the update, and where the update sweeps each interior half-cell's velocity span, ``|d| >= |u_k -
  u_j| / 2`` (the sign change crosses the dual cell within the update; where it moves through it in several,
  as next to a bore, ``"released"``'s reading is kept: without that gate ``chute-profile-held-rear-bore``
  failed at 19 cells, a boundary between the bore and the held region that reversed). Everywhere else the forces
  are ``"released"``'s bit for bit (:func:`lagrangian._kernels.swept_friction_sign_np`). Measured (session 14),
  the fuzz's alternation at 8 / 12 / 16-24 / 32 / 48 cells, ``"released"`` -> ``"swept"``:
  ``profile-box-reversal-dual-wiggle`` 2 2 3 3 7 2 9 5 2 5 4 5 2 -> 2 at every one;
  ``profile-box-climb-reversal-wiggle`` 2 2 7 5 2 6 7 3 2 2 2 2 2 -> 2 at every one; every other regression scene
  keeps its verdicts at 16-24 cells.
* **Shock viscosity** (``shock_viscosity``, c_q). A bore narrower than the cells (the viscous width
  ``2 mu / [u]`` of mu = 0.02 is 0.03 where the frictionless rear of F34's ``chute-cap-rear-bore`` slides at
  [u] ~ 1.3 into the slow pile, against cells of 0.13-0.5 at 16 cells) rings: h behind it alternates. The
  von Neumann-Richtmyer viscosity spreads it over a few cells at any resolution: each cell carries, while
  it is compressed, the pressure ``q_i = c_q h_i min(u_{i+1} - u_i, 0)^2`` (0 while it extends), and
  boundary j the force ``-(q_j - q_{j-1})`` over its lumped mass M_j (the margins too, q = 0 outside the
  pile). Units: q has those of the earth pressure ``eps K cos zeta h^2 / 2`` (the force per unit width over
  rho g L H, with u in units of sqrt(g L)); dimensionally ``q = c_q rho h [u]^2``, the same c_q, so it does
  not depend on eps, L or H, and ``q / (beta h^2 / 2) = 2 c_q (du / c)^2`` with c the wave speed. It is
  the same number at every resolution: du is the velocity jump over one cell, so a bore of jump [u]
  spreads over a number of cells that grows like sqrt(c_q) and not with the mesh (the stress
  c_q h ([u] / N)^2 inside a bore of N cells must carry its momentum jump, of order h [u]^2), where mu's
  width in cells, ``2 mu / ([u] dl)``, shrinks with the cells. Where u is smooth, du =
  u_xi dl and q = O(dl^2): the acceleration is O(dl^2) away from the margins, O(dl) within a few cells
  of one (h_xi / h ~ 1 / distance) and at a margin boundary (``4 c_q u_xi^2 dl``); so the scheme's
  solution and its limit are unchanged. Momentum: the forces telescope. Energy: their power is
  ``sum_i q_i (u_{i+1} - u_i) = -c_q sum_i h_i |min(du_i, 0)|^3 <= 0``. Explicit in either viscosity mode
  (q is nonlinear), with the step limit ``min_j M_j / (k_{j-1} + k_j)``, ``k_i = 2 c_q h_i |min(du_i, 0)|``
  (dq_i / d du_i: 2 over the Gershgorin bound of the linearized term; with cfl <= 1 an update by it
  alone lowers ``sum M u^2 / 2``). ``shock_viscosity=None`` (the default) takes :data:`SHOCK_VISCOSITY_DEFAULTS`:
  0 for the paper's scheme (Eqs. 6-13 with the paper's viscosity; adding c_q moves its deposit's rear,
  below: a decision), 1.0 for ``"dissipative"`` (0.5 in sessions 8-11; session 12, below), 0 for
  ``"dissipative_h2"``. The end game's inviscid
  finish (**Rest**) keeps it (q vanishes with the compression). Measured (session 8, stress_findings.md
  F34 lag8 addendum; ``"dissipative"`` with its default ``pressure_form="energy"``): the fuzz's alternation
  at 8 / 12 / 16 / 20 / 24 / 32 / 48 cells, ``chute-cap-rear-bore`` ``"dissipative"``: c_q = 0: 4 / 5 / 4 /
  6 / 6 / 4 / 2; 0.25: 4 / 4 / 4 / 4 / 3 / 2 / 2; 0.5, 1, 2: 3 / 3 / 3 / 3 / 3 / 2 / 2; the paper form 0: 6 /
  6 / 6 / 5 / 5 / 4 / 3, 0.5: 3 / 4 / 4 / 3 / 3 / 3 / 2, 1 and 2: 3 / 3 / 4 / 3 / 3 / 2 / 2.
  ``profile-cap-rear-bore`` ``"dissipative"`` 0: 4 / 5 / 6 / 4 / 3 / 2 / 2, 0.5 to 2: 4 / 3 / 3 / 2 / 2 / 2 /
  2; paper 0: 6 / 7 / 6 / 4 / 4 / 3 / 3, 0.5: 4 / 3 / 3 / 3 / 4 / 4 / 2. ``profile-box-isotropic-wiggle``
  (paper) 0: 3 / 3 / 6 / 3 / 3 / 2 / 2, 0.5: 5 at 16, 1: 3 / 3 / 3 / 3 / 2 / 2 / 2. No help where the flow
  is nearly pressureless and the compression slow (the drag-built heads of ``plane-box-drag-head`` and
  ``chute-box-front-wiggle``: du ~ 0.02 per cell, q ~ 1e-3 c_q; with c_q >= 1 the dissipative front wiggle
  is 4 at 16-32 cells but still 6 / 5 at 8 / 12). Converged results, pluss87 at rest (explicit), front
  / rear at 100 / 200 / 400 cells: ``"dissipative"`` c_q = 0: 11.2552 / 11.2416 / 11.2325 (11.2270 at
  800), rear 7.5707 / 7.5803 / 7.5846 (7.5886); 0.5: 11.2633 / 11.2508 / 11.2364, rear 7.5706 / 7.5792 /
  7.5853; 1: 11.2552 / 11.2559 / 11.2385, rear 7.5687 / 7.5795 / 7.5853 (the front's shift with 0.5,
  8e-3 / 9e-3 / 4e-3, below the baseline's own change per doubling, 1.4e-2 / 9e-3 / 5e-3; implicit, 400 / 800 / 1600 /
  3200 cells, 0: 11.2298 / 11.2267 / 11.2253 / 11.2234, 0.5: 11.2338 / 11.2287 / 11.2257 / 11.2236, the
  shift 3.9e-3 / 1.9e-3 / 4.5e-4 / 2.1e-4: the same limit, the rear within 6e-5 from 800 cells on;
  the stop time 8.97 / 9.00 / 9.31 -> 8.98 / 8.99 / 9.03). The paper form's rear moves: 7.3097 / 7.3259 /
  7.3351 at 100 / 200 / 400 cells with 0, 7.5814 / 7.4575 / 7.3714 with 0.5 (the shift 0.27 / 0.13 / 0.04
  shrinks), 7.6593 / 7.6060 / 7.4851 with 1, 7.6468 / 7.6699 / 7.6223 with 2; its front within 3e-3
  (11.4278 / 11.4202 / 11.4185 -> 11.4250 / 11.4231 / 11.4188 with 0.5).
  *Session 12: c_q = 1 for ``"dissipative"``.* Session 8 took the smallest c_q of 0.25 / 0.5 / 1 / 2 that
  closed the rear bores; the same rule over the bores found since, at the fuzz's resolutions (16-24 cells
  since session 10), gives 1. ``chute-box-held-middle-wiggle`` (a box on the 20 deg chute whose rear slides
  into a region of the pile that has come to rest): the material arriving at the held region makes a bore one
  cell wide that runs back cell by cell (16 cells, t = 9.0: du = -0.45 across cell 4 while the held cells
  5-10 are frozen), and h alternates over 7 cells at 16 cells with 0.5. Alternation at 8 / 12 / 16-24 / 32 /
  48 cells, c_q = 0.5 -> 1: 5 / 5 / 7 4 4 5 3 3 4 5 2 / 4 / 2 -> 5 / 3 / 4 3 2 3 3 3 4 4 4 / 4 / 4 (2:
  3 3 4 2 2 2 3 2 2 / 4 at 16-24 / 32); ``chute-box-front-wiggle`` (the drag head above) 6 / 5 / 6 4 4 4 4 4 4 4 4 /
  4 / 3 -> 6 / 5 / 4 4 4 4 4 4 4 4 4 / 4 / 3: at 16 cells the last output's 6 falls to 4, the head itself is
  not touched (8 and 12 cells unchanged). The cost, over every regression scene at 16-24 cells (the
  resolutions that fail, 0.5 -> 1.0): ``chute-cap-runout-drag-wiggle`` (Eq. (13)'s K switch, not a bore) 17, 19,
  20 -> 19, 20, 21; ``profile-box-reversal-dual-wiggle`` 16, 18 -> 18, 20; ``plane-box-slump-held-wiggle`` 16 ->
  16, 18; ``chute-profile-held-rear-bore`` 17 -> 17, 18, 22; the others keep their verdicts. pluss87 at rest
  (session 12, the present defaults; explicit at 100 / 200, implicit at 400):
  front 11.2644 / 11.2515 / 11.2344 -> 11.2558 / 11.2562 / 11.2367, rear 7.5706 / 7.5792 / 7.5809 -> 7.5687 /
  7.5795 / 7.5806, stop 8.979 / 8.994 / 9.647 -> 8.981 / 8.994 / 9.647; implicit at 800 / 1600 cells front
  11.2290 / 11.2257 -> 11.2298 / 11.2261, rear 7.5863 / 7.5884 -> 7.5862 / 7.5883 (the shift 8.6e-3 / 4.7e-3 /
  2.3e-3 / 8e-4 / 4e-4 from 100 to 1600 cells: the same limit).
* **The drag's thickness** (``drag_form``; the default, None, is :data:`DRAG_FORM_DEFAULTS`: ``"limited"`` in the
  dissipative form since session 16, ``"centred"`` in the paper form (the published scheme) and
  ``"dissipative_h2"``; stress_findings.md F34 session-15 and session-16 addenda). The drag (c/eps) u_j^2 / h at
  boundary j needs a thickness there; the margins take their margin cell's. The published reading
  (``"centred"``) is the dual cell's, ``(m_{j-1} + m_j) / (xi_{j+1} - xi_{j-1})``. Where the drag balances gravity
  and the pressure is weak (eps 0.01, no friction: F34's drag heads) u_j = f(h) with f rising (f ~ sqrt(h)), so
  h obeys a kinematic wave that runs downstream relative to the material (at ~u / 2), and the centred reading
  discretises it dispersively: an odd-even head forms at the front, which mu and the shock viscosity (du ~ 0.02
  per cell) cannot damp. ``"upwind"`` reads the cell upstream of j by the sign of u_j (u_{j} = f(h_{j-1}) for
  u > 0: dh_i/dt ~ -(f(h_i) - f(h_{i-1})), monotone), an O(dl) change of the drag. ``"limited"`` is
  ``h_up + phi (h_c - h_up)`` with ``phi = min(1, 2 s / (1 + s))``, van Leer's weight of ``s = 4 theta``
  (:data:`lagrangian._kernels.DRAG_THETA_SCALE`), for theta > 0 and 0 for theta <= 0, where ``theta = (h_up -
  h_uu) / (h_dn - h_up)`` is the ratio of consecutive differences of h: the upstream cell at an extremum or a kink
  (the head), the centred value where h is monotone with theta >= 1/4 (a tail whose cells thicken by up to a
  factor 4 from one to the next: theta = 1 / ratio), and centred next to a margin, where there is no second
  upstream cell (:func:`lagrangian._kernels.drag_thickness_np`). The drag stays a resistance with the stopping
  rule in every form, so its power is <= 0 whatever the thickness. Session 15 (lagd16) had van Leer's weight of
  theta itself (phi in [0, 2]) with h = 0 beyond a margin: a tail's theta ~ 1/3 read half-way to the thinner
  upstream cell, O(1) more drag in every rear tail, and that failed ``chute-cap-drag-tail-18`` (6 at 18 cells:
  the drag-balanced tail slides off the slope into the held deposit, whose rear cell froze thinner) and
  ``chute-cap-runout-drag-wiggle`` at 24 (6), which the centred drag passes; it stayed an option. Alternation
  at 8 / 12 / 14 / 16-24 / 28 / 32 / 40 / 48 cells, centred -> limited (session 16's): ``plane-box-drag-head``
  6 6 6 6 6 6 6 5 5 5 5 5 4 4 3 2 -> 2 at every one (0 at 48); ``arc-box-drag-head`` 5 6 6 6 5 5 5 5 5 5 5 4 4 4 4 3
  -> 4 ... 4 3 3 3; ``plane-profile-drag-head`` 5 6 6 6 5 5 5 4 ... 4 3 3 2 -> 4 4 4 4 4 3 3 3 4 ... 4 3 3;
  ``chute-cap-drag-tail-18`` the centred drag's figures (4 at most); ``chute-cap-runout-drag-wiggle`` passes where
  the centred drag does (it fails 19-21 with either, the K switch). A scale of 2 fails the run-out wiggle at 17
  and 18; 3, 4 and 5 pass every scene the centred drag passes.
* **Rest.** A velocity update that leaves every boundary exactly at rest, followed by a second one
  (after a drift that moves nothing) that does too; the stop time is the level of the first. From then
  on the state is the same for ever, so with ``t_end`` given the remaining outputs hold it. Also a
  *fixed point of the scheme*: an update that reproduces every nonzero velocity bit for bit while
  ``xi + dt u == xi`` in floating point at every moving boundary: every later step repeats it, nothing
  moves again, and the state is reported at rest (u = 0) from that step, with the largest residual
  velocity in ``info["rest_residual_u"]`` and the reason saying so. It arises where a velocity-dependent
  resistance (drag (c/eps) u^2/h at a thin margin, or the viscous coupling to resting neighbours)
  balances a drive just above friction, so the velocity decays only asymptotically (F5; measured
  residuals 6e-14 ... 2e-12).
  And the *end game*, for a deposit that has come to rest up to a creep the update keeps alive: an
  update after which every moving boundary has flowed (was once left faster than ``dtau R`` by an
  update, ``dtau`` the update's span, R the resistance per unit mass) and is slower than that, while
  the state with u = 0 at every boundary is held, ``|a| <= R`` everywhere (u = 0: the viscosity
  vanishes, K is set-valued wherever a boundary has moved, see **K at rest**; the curvature load and
  the drag vanish too). Where that holds the stopping rule would stop such a boundary from rest, and
  the velocities set to 0 are below what it removes in one update (O(dx) at fixed CFL, so the
  criterion tends to "u = 0 and held" under refinement; a boundary moves O(dx^2) per step at that
  speed). The run stops at the ``ENDGAME_UPDATES``-th (100) update that finds it (counted over the
  run), at that level, with u = 0 stored back; the largest velocity set to 0 is in
  ``info["rest_creep_u"]``, the count in ``info["endgame_updates"]``, the reason says so. Why 100: a
  run that the update brings to rest passes through the end game in its last 1-3 updates (28 on
  tai_curved_bed at 64 cells, the most measured), so with 100 such a run rests bit for bit as before
  (pluss87 at 100 cells, every form and viscosity; the stress scenes at 16 and 64 cells, both forms;
  at 400 cells counter_slope with the paper's form, slow_start with ``"dissipative"``, pluss87 with
  ``"dissipative"``; tai_curved_bed at 256 cells with the paper's form), while a creep that lives in it
  stops after ~400 steps. After a static test that fails the next is made
  16 steps later at the earliest (``ENDGAME_RETRY``): a creep that is slow but not held (below) would
  otherwise pay a second evaluation of the forces at every step.
  "Has flowed" keeps a release or a pile that starts slowly from being stopped before it has moved.
  What it stops (F24): the ``"dissipative"`` deposit on counter_slope at 400 cells, whose rear margin
  (boundaries 0-4) does not decay but stick-slips in a cycle of 4 steps, |u| ~ 1e-5 ~ dtau R: a
  boundary at rest next to a moving one takes K by the sign of du/dxi (the neighbour's velocity, at
  the stopping rule's scale), K_act does not hold it and K_pass does, and the cycle repeats for ever
  (it rests at t = 13.34 now, the paper's form at 13.26). The same on slow_start at 400 cells with the
  paper's form, which came to rest at t = 80.4 after such a creep and now stops at 66.08 (the front
  the same, the rear 8.4e-5 further down: the creep had moved it up the slope by that much);
  drag_thin_margins at 64 cells with ``"dissipative"``, at rest at 118.2 (before: not by the time
  limit, 120).
  *The inviscid finish.* A creep can also be held back by the artificial viscosity alone: the state
  with u = 0 is not held (a few boundaries exceed friction), and the viscous stress to the resting
  neighbours keeps the slab they drag along slower than ``dtau R``. Its motion lowers the excess, so
  it approaches the friction threshold overdamped, ``dx/dt ~ excess / c`` with the conductance
  ``c = mu h / dl`` of the cell across which the slab meets the resting mass: exponentially, with a
  half-life proportional to mu N (counter_slope+isotropic, ``"dissipative"``, mu = 0.02: 2.6 / 5.3 /
  ~10 at 100 / 200 / 400 cells; at 200 cells with mu = 0.01: 2.7). It reaches no static balance in
  finite time (the fixed-point rule above ends it, at t = 87 / 145 / 214), and the time to rest grows
  without bound under refinement at fixed mu: a property of the artificial viscosity, not of the model
  (Savage-Hutter has none). Without it the excess boundaries slide on under Coulomb friction and stop
  in finite time in a state static friction holds (from the 400-cell creep at t = 40: 2.3e-5 further,
  at rest 1.1 time units later). So, where K is constant (no pressure, or K_act = K_pass), the
  ``ENDGAME_DROP``-th (100) consecutive static test that fails in a creep, ``ENDGAME_DROP_TIME`` (10)
  or more after the first of them (an update that is no creep, or a test that holds, starts the count
  again), ends its step, and the run goes on without the artificial viscosity (``visc`` and
  ``implicit`` off: status ``INVISCID`` of :func:`lagrangian._kernels.advance`;
  ``info["inviscid_from"]``, the reason says so); a rest by the update follows. Where it acts the
  viscosity has nothing left to do: every moving boundary is slower than friction removes in one update
  (no shock, no front). Not with K_act != K_pass: there the viscosity also damps the K switching, and
  without it a deposit's margin is not stable (pluss87 at 800 cells, implicit, ``"dissipative"``: a
  settling creep that the end game stops at t = 15.67 had its viscosity dropped at 14.29 by an earlier
  form of this rule; the rear margin's excess grew from 6 % to 1e4 and the mesh tangled at 17.16). Not
  after a few steps: the count alone (at least 1,600 steps, the tests being ``ENDGAME_RETRY`` apart)
  shrinks in time with the step, hence the time. Runs with K_act != K_pass are unchanged by
  construction; of the K = 1 runs measured, those that the update or the end game brings to rest are
  bit for bit the same (stop time, front, rear, steps; e.g. the stress scenes at 16 and 64 cells, both
  forms, but tai_curved_bed at 64 with ``"dissipative"``; tai_curved_bed at 256 cells with the paper's
  form), and those that ended at a fixed point rest earlier where the viscous approach was heading:
  counter_slope+isotropic ``"dissipative"`` at 100 / 200 / 400 cells 87.1 / 145.0 / 213.8 -> 27.7 /
  29.0 / 34.6, the paper's form at 400 cells 32.62 -> 31.64; tai_curved_bed ``"dissipative"`` at 64 /
  128 / 256 cells 37.8 / 44.6 / 91.7 -> 28.7 / 24.4 / 24.2; F5's drag scene at 32 cells 94.8 -> 83.7.
  Fronts and rears the same (to 4e-7), every boundary within 4.7e-5 of the fixed point's (0.5 % of a
  mean cell or less) (stress_findings.md F24).
* **Energy: the paper's viscosity** (``viscosity_form="paper"``, the default) is ``mu d2u/dxi2`` at the
  interior boundaries (not weighted by h). It is not dissipative where h varies: its power
  ``-mu int h_xi u u_xi`` is positive at a margin where h falls while u grows outwards, and it is not the
  divergence of a stress (the margin boundaries feel nothing, so momentum is not conserved). Measured
  with the stress suite's energy functional (rise of the corrected energy over the energy released),
  explicit, run to rest: box release on the pluss87 chute with K = 1: 6.5e-4, 1.8e-3, 3.1e-3, 4.8e-3 at
  32, 64, 128, 256 cells; tai_curved_bed (K constant): 4.6e-3, 2.1e-3, 2.1e-3, 2.5e-3. It grows or stays
  with resolution, and the dam-break front runs away with refinement at fixed mu (F2).
* **Energy: the dissipative viscosity** (``viscosity_form="dissipative"`` or ``"dissipative_h2"``).
  Derivation: a continuum term ``(1/h) d/dxi (nu du/dxi)`` with ``nu >= 0`` is the divergence of a
  viscous stress ``sigma = nu u_xi`` per unit mass; with ``h (u_t + u u_xi) = ... + sigma_xi`` and the mass
  balance its power is ``int u sigma_xi = -int nu u_xi^2 <= 0`` (free margins: no stress outside the
  pile) and its momentum ``int sigma_xi = 0``. On the mesh each cell i carries ``sigma_i = c_i du_i``,
  ``du_i = u_{i+1} - u_i``, ``c_i = nu_i / dl_i >= 0``; boundary j has the lumped mass ``M_j``
  (**Lumped masses**) and the force ``sigma_j - sigma_{j-1}``, so its acceleration is
  ``(sigma_j - sigma_{j-1}) / M_j``. Momentum: ``sum_j M_j a_j = sum_j (sigma_j - sigma_{j-1}) = 0`` (the
  sum telescopes). Power: ``sum_j M_j u_j a_j = -sum_i sigma_i du_i = -sum_i c_i du_i^2 <= 0``
  (summation by parts), so the viscous term alone can only lower the scheme's kinetic energy
  ``sum M_j u_j^2 / 2``; any positive masses and any choice of cells with ``c_i = 0`` keep both
  identities.

  - ``"dissipative"``: ``nu = mu h`` (the operator ``(1/h)(mu h u_xi)_xi``; the paper's ``mu u_xx``
    where h is uniform), no stress in the two margin cells. There ``(1/h)(h u_xi)_xi = u_xx + u_xi h_xi/h``
    is singular; with stress in them the margin boundary (lumped mass h dl / 4) is braked by
    ``4 mu u_xi / dl``, unbounded as dl -> 0, and a margin at the friction threshold creeps viscously
    instead of stopping (pluss87 at 400 cells never came to rest). Without it the singularity moves one
    cell in: the dam-break front at fixed mu = 0.02 falls further behind as the mesh is refined (below).
  - ``"dissipative_h2"``: ``nu = mu h^2`` (h in units of H: the operator ``(1/h)(mu h^2 u_xi)_xi``, the
    paper's term where h = 1, i.e. the scene's thickness scale; a viscosity proportional to the depth),
    stress in every cell. Regular at the margins: the margin boundary gets ``4 mu h u_xi / dl``, which
    stays bounded where h ~ distance (a cap) and vanishes at a dry front (h ~ s^2). But it is weak
    wherever the flow is thinner than H (a deposit of h ~ 0.2 has a fifth of the viscosity of the
    ``"dissipative"`` form), and the coarse meshes ripple: the stress suite's hard scenes at 16 / 32 / 64
    cells pass every invariant in 27 of 41 runs with it, 38 with ``"dissipative"``, 35 with the paper's
    form (pluss87 at 32 cells: longest alternation of the second difference of h 12, against 3).
    ``"dissipative"`` is the recommended dissipative form; ``"dissipative_h2"`` is kept for studies.

  Time discretization: explicit (forward Euler inside the velocity update) the viscous step does not
  raise ``sum M u^2`` when ``dt lambda_max <= 2``; Gershgorin on ``M^-1 S`` gives
  ``lambda_max <= max_j 2 (c_{j-1} + c_j) / M_j``, hence the limit ``dt <= min_j M_j / (c_{j-1} + c_j)``
  (times cfl; for ``"dissipative"`` never below the paper's ``dxi_min^2 / (2 mu)``). Implicit: backward
  Euler ``(M + dtau S) v = M u*`` with the symmetric positive semi-definite stiffness S (tridiagonal,
  Thomas algorithm) dissipates for any step and keeps ``sum M v``.

  Measured with the margin masses m/4 (session 4; rise of the stress suite's corrected energy over the
  energy released, explicit, to rest, 32 / 64 / 128 / 256 cells): box release on pluss87 with K = 1:
  paper 6.5e-4 / 1.8e-3 / 3.1e-3 / 4.8e-3, both dissipative forms 0 (with the masses m/2 before:
  dissipative 5.3e-4 at 32 cells, h2 2.5e-5 / 2.0e-5 at 32 / 64, the margins' F19 work);
  tai_curved_bed: paper 4.6e-3 / 2.1e-3 / 2.1e-3 / 2.5e-3, ``"dissipative"`` 0 (round-off, 4e-16),
  ``"dissipative_h2"`` 4.0e-5 / 0 / 0 / 0 (the 32-cell rise is not the margin weights, 3.9e-5 with either,
  and not the viscous term, whose power is <= 0 exactly; not explained). Dam break, implicit,
  mu = 0.02, t = 1, front error at 64 / 256 / 1024 / 4096 / 16384 cells: paper -0.086 / +0.125 / +0.440 /
  +0.959 at 64 ... 4096 (runs away), ``"dissipative"`` -0.168 / -0.198 / -0.276 / -0.345 / -0.391 (falls
  behind), ``"dissipative_h2"`` -0.296 / -0.301 / -0.305 / -0.307 / -0.307 (bounded; but with the margin
  masses m/2 the limit was -0.226, and the front at mu is about the front at 2 mu of the m/2 lumping:
  the margin boundary's viscous braking sets it, a margin layer that does not vanish with dl, so this is
  not a mesh-independent viscous solution's front; as mu -> 0 both go to 0). Cap at t = 2, L1 of h at
  50 ... 400 cells: mu = 0.02 paper 5.8e-4 -> 6.6e-5 (the paper's term vanishes for u linear),
  dissipative 0.044 -> 0.039, h2 0.0357 ... 0.0358 (each converges to its own viscous solution);
  mu = 0.1 dxi: orders 1.93 / 0.97 / 0.99. Their runouts differ from the paper's by O(mu), not vanishing
  with N (see the closing notes for pluss87 in mm). ``"dissipative"`` deposits approached rest slowly (a
  boundary at the friction threshold, coupled viscously to resting neighbours, creeps: stop time on
  tai_curved_bed 14.5 / 37.8 / 44.6 / 91.7 at 32 ... 256 cells, against 15.5 / 15.5 / 15.4 / 15.3 with
  ``"dissipative_h2"`` and 16 ... 20 with the paper's form; pluss87 9.0 / 22.5 / 48.9 at 100 / 200 /
  400 cells); on tai_curved_bed (K = 1) the end game's inviscid finish (**Rest**) ends that creep:
  14.5 / 28.7 / 24.4 / 24.2. ``"dissipative_h2"`` on pluss87 at 400 cells did not come to rest by the
  time limit: its rear margin crept backwards (max |u| 4.6e-4 at t = 120, decaying like t^-0.8; the same
  with the masses m/2); a deposit static friction holds at u = 0, so the end game (**Rest**) stops it
  at t = 57.86 (the front the same, the rear at 7.5096, 0.020 further down than the creep had taken it
  by t = 120).
* **Failure.** A cell whose length falls to zero, or whose thickness passes 100 times the release's
  greatest (a collapsing cell: the first sign of a shock with too little viscosity), a non-finite value
  (of a velocity, or of the drive or resistance: the core's stopping rule maps a NaN drive to 0, so the
  inputs are tested too), or the step limit (the place is the centre of the smallest cell):
  :class:`savage_hutter.SolverError` with the time and place.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

import savage_hutter as sh
from savage_hutter.effects import CoulombFriction, Drag, EarthPressure, VariableFriction

from . import _kernels as K

__all__ = ["Options", "Terms", "build_terms", "initial_mesh", "solve"]

#: output spacing (dimensionless time) when running to rest without output times
REST_OUTPUT_SPACING = 0.1
#: number of output times when t_end is given without output times
DEFAULT_OUTPUTS = 101
#: drag: thickness floor as a fraction of the release height
DRAG_H_MIN = 1e-6
#: a cell thicker than this multiple of the release's greatest thickness counts as collapsed (tangled)
COLLAPSE_THICKNESS = 100.0
#: the forms of the artificial viscosity and their kernel codes
VISCOSITY_FORMS = {"paper": K.PAPER, "dissipative": K.DISSIPATIVE, "dissipative_h2": K.DISSIPATIVE_H2}
#: the forms of the pressure force at the interior boundaries and their kernel codes (Pressure force)
PRESSURE_FORMS = {"paper": K.PRESSURE_PAPER, "energy": K.PRESSURE_ENERGY}
#: the choices of K at the interior boundaries and their kernel codes (K at a local extremum of u)
K_FORMS = {"node": K.K_NODE, "dual": K.K_DUAL, "dual_update": K.K_DUAL_UPDATE, "dual_smooth": K.K_DUAL_SMOOTH,
           "dual_stop": K.K_DUAL_STOP}
#: the K form of each viscosity form when ``k_form`` is None (K of the dual cell)
K_FORM_DEFAULTS = {"paper": "dual", "dissipative": "dual_update", "dissipative_h2": "dual"}
#: the shock viscosity c_q of each viscosity form when ``shock_viscosity`` is None (Shock viscosity)
SHOCK_VISCOSITY_DEFAULTS = {"paper": 0.0, "dissipative": 1.0, "dissipative_h2": 0.0}
#: the friction forms and their kernel codes (Friction of the dual cell)
FRICTION_FORMS = {"node": K.FRICTION_NODE, "dual": K.FRICTION_DUAL, "partly_held": K.FRICTION_PARTLY_HELD,
                  "released": K.FRICTION_RELEASED, "swept": K.FRICTION_SWEPT}
#: the friction form of each viscosity form when ``friction_form`` is None (Friction of the dual cell)
FRICTION_FORM_DEFAULTS = {"paper": "node", "dissipative": "swept", "dissipative_h2": "node"}
#: the drag forms (the thickness of the drag at a boundary) and their kernel codes (The drag's thickness)
DRAG_FORMS = {"centred": K.DRAG_CENTRED, "upwind": K.DRAG_UPWIND, "limited": K.DRAG_LIMITED}
#: the drag form of each viscosity form when ``drag_form`` is None
DRAG_FORM_DEFAULTS = {"paper": "centred", "dissipative": "limited", "dissipative_h2": "centred"}
#: kernel steps between returns to Python (progress bar, step limit)
CHUNK_STEPS = 20_000


def _option_error(key: str, reason: str) -> sh.SceneError:
    """A bad argument of :func:`solve` (a :class:`savage_hutter.SceneError`, hence a ValueError)."""
    return sh.SceneError("lagrangian.solve", key, reason)


@dataclass(frozen=True)
class Options:
    """Checked options of :func:`solve`.

    Attributes
    ----------
    mu : float
        Artificial viscosity (>= 0; the paper used 0.01 to 0.03).
    cfl : float
        Courant number in (0, 1]; it scales the wave limit and the explicit viscous limit alike.
    viscosity : str
        ``"explicit"`` (dt <= dxi_min^2 / (2 mu) as well) or ``"implicit"`` (tridiagonal solve).
    viscosity_form : str
        ``"paper"`` (mu d2u/dxi2 at interior boundaries) or ``"dissipative"`` (the divergence of the cell
        stresses mu h du/dxi over the lumped nodal masses; its power is <= 0).
    pressure_form : str
        ``"paper"`` (Eq. (11)'s difference at the interior boundaries) or ``"energy"`` (the dual-cell
        integral of -beta h h_xi over the lumped mass, -dP/dxi_j / M_j where beta is constant).
    k_form : str or None
        ``"dual"`` (each cell's K by the sign of its own strain, averaged over the boundary's dual cell by
        mass, where the boundary flows through its dual cell), ``"dual_update"`` (the same mean where the
        boundary is faster than the friction at rest removes in one update), ``"dual_smooth"`` (that, each
        cell's K by its strain rate smoothed 1 / 2 / 1 over its neighbours), ``"dual_stop"`` (``"dual_update"``,
        and K set-valued like static friction where the boundary and its neighbours have flowed and are within
        one update's stop; an option, session 15) or ``"node"`` (Eq. (13) at each
        interior boundary by the sign of u_{j+1} - u_{j-1}). None: the viscosity form's default,
        :data:`K_FORM_DEFAULTS` (the attribute then holds it).
    shock_viscosity : float or None
        c_q of the quadratic viscosity in compression, ``q_i = c_q h_i min(du_i, 0)^2`` per cell (>= 0;
        0 switches it off; **Shock viscosity**). None: the viscosity form's default,
        :data:`SHOCK_VISCOSITY_DEFAULTS` (the attribute then holds that number).
    friction_form : str or None
        ``"node"`` (Coulomb's friction at the boundary, the dual cell moving as one), ``"dual"`` (the mean
        kinetic friction of the dual cell where u changes sign inside it; **Friction of the dual cell**) or
        ``"partly_held"`` (``"dual"``, and at a release edge the held half of the dual cell in static balance;
        **The partly held dual cell**, an option) or ``"released"`` (the same only where the held region
        shrinks, by the order of the stops and starts beside it; **The partly held dual cell where the held
        region shrinks**, the ``"dissipative"`` default in session 13) or ``"swept"`` (``"released"``, and the
        dual cell's friction averaged over the update where a boundary reverses within it; **The dual cell's
        friction over the update**, the ``"dissipative"`` default since session 14).
        None: the viscosity form's default, :data:`FRICTION_FORM_DEFAULTS` (the attribute then holds it).
    drag_form : str or None
        The thickness of the drag (c/eps) u^2 / h at an interior boundary: ``"centred"`` (the mass of its two
        cells over their length, the published scheme), ``"upwind"`` (the cell upstream by the sign of u) or
        ``"limited"`` (centred where h is smooth, upwind at an extremum or kink of h: van Leer's weight;
        :func:`lagrangian._kernels.drag_thickness_np`). None: :data:`DRAG_FORM_DEFAULTS`.
    top : str
        ``"open"`` (the default: the mesh runs on above the bed's top along its straight continuation) or
        ``"wall"`` (the bed's top, xi = 0, is a wall, as the Eulerian grid's: the rear boundary cannot pass it;
        **The wall at the top**, an option).
    """

    mu: float = 0.02
    cfl: float = 0.5
    viscosity: str = "explicit"
    viscosity_form: str = "paper"
    pressure_form: str = "paper"
    k_form: str | None = None
    shock_viscosity: float | None = None
    friction_form: str | None = None
    top: str = "open"
    drag_form: str | None = None

    def __post_init__(self) -> None:
        if isinstance(self.mu, bool) or not (isinstance(self.mu, (int, float)) and math.isfinite(self.mu)
                                              and self.mu >= 0.0):
            raise _option_error("mu", f"must be a finite number >= 0, got {self.mu!r}")
        if not (isinstance(self.cfl, (int, float)) and 0.0 < self.cfl <= 1.0):
            raise _option_error("cfl", f"must be in (0, 1], got {self.cfl!r}")
        if self.viscosity not in ("explicit", "implicit"):
            raise _option_error("viscosity", f"must be 'explicit' or 'implicit', got {self.viscosity!r}")
        if self.viscosity_form not in VISCOSITY_FORMS:
            raise _option_error("viscosity_form", "must be 'paper', 'dissipative' or 'dissipative_h2', "
                                                  f"got {self.viscosity_form!r}")
        if self.pressure_form not in PRESSURE_FORMS:
            raise _option_error("pressure_form", f"must be 'paper' or 'energy', got {self.pressure_form!r}")
        if self.k_form is None:
            object.__setattr__(self, "k_form", K_FORM_DEFAULTS[self.viscosity_form])
        if self.k_form not in K_FORMS:
            raise _option_error("k_form", "must be 'node', 'dual', 'dual_update', 'dual_smooth' or 'dual_stop', "
                                          f"got {self.k_form!r}")
        cq = self.shock_viscosity
        if cq is None:
            cq = SHOCK_VISCOSITY_DEFAULTS[self.viscosity_form]
            object.__setattr__(self, "shock_viscosity", cq)
        if isinstance(cq, bool) or not (isinstance(cq, (int, float)) and math.isfinite(cq) and cq >= 0.0):
            raise _option_error("shock_viscosity", f"must be a finite number >= 0, got {cq!r}")
        if self.friction_form is None:
            object.__setattr__(self, "friction_form", FRICTION_FORM_DEFAULTS[self.viscosity_form])
        if self.friction_form not in FRICTION_FORMS:
            raise _option_error("friction_form",
                                f"must be 'node', 'dual', 'partly_held', 'released' or 'swept', got {self.friction_form!r}")
        if self.top not in ("wall", "open"):
            raise _option_error("top", f"must be 'wall' or 'open', got {self.top!r}")
        if self.drag_form is None:
            object.__setattr__(self, "drag_form", DRAG_FORM_DEFAULTS[self.viscosity_form])
        if self.drag_form not in DRAG_FORMS:
            raise _option_error("drag_form", f"must be 'centred', 'upwind' or 'limited', got {self.drag_form!r}")


@dataclass(frozen=True, eq=False)
class Terms:
    """The source terms of Eq. (11) for one scene, as the kernels take them: each a tuple of its constants
    and a flag, ``ON`` or ``OFF`` (:func:`lagrangian._kernels.term`; the curvature three arrays, empty where
    it is off: :func:`lagrangian._kernels.curvature_term`), so that every scene runs the same compiled
    kernels.

    See :mod:`lagrangian._kernels` for the layout. ``bed`` is ``(s, zeta_nodes)``.
    """

    bed: tuple
    pressure: tuple
    coulomb: tuple
    variable: tuple
    curvature: tuple
    drag: tuple
    visc: tuple
    implicit: tuple
    shock: tuple = K.term("shock")
    wall: tuple = K.term("wall")

    def kernel_args(self) -> tuple:
        """The term arguments in the order :func:`lagrangian._kernels.advance` takes them (after ``bed_s,
        bed_z``)."""
        return (self.pressure, self.coulomb, self.variable, self.curvature, self.drag, self.visc,
                self.implicit, self.shock, self.wall)

    def force_args(self) -> tuple:
        """The term arguments in the order :func:`lagrangian._kernels.node_forces` takes them (after
        ``bed_s, bed_z``)."""
        return (self.pressure, self.coulomb, self.variable, self.curvature, self.drag, self.visc, self.shock)


def build_terms(scene, options: Options, effects: tuple | None = None) -> Terms:
    """Compose the terms of Eq. (11) from the scene's effects (:func:`savage_hutter.build_effects`)."""
    effects = sh.build_effects(scene) if effects is None else effects
    bed = scene.bed
    bed_arr = (np.ascontiguousarray(bed.s, dtype=float), np.ascontiguousarray(bed.zeta_nodes, dtype=float))
    ep = sh.find_effect(effects, EarthPressure)
    pressure = K.term("pressure", (ep.eps, ep.k_act, ep.k_pass, PRESSURE_FORMS[options.pressure_form],
                                   K_FORMS[options.k_form]) if ep is not None else None)
    cf = sh.find_effect(effects, CoulombFriction)
    vf = sh.find_effect(effects, VariableFriction)
    if (cf is None) == (vf is None):
        raise ValueError("the effects must hold exactly one friction law")
    ff = FRICTION_FORMS[options.friction_form]
    coulomb = K.term("coulomb", (cf.mu, ff) if cf is not None else None)
    variable = K.term("variable", (vf.mu_f, vf.mu_r, ff) if vf is not None else None)
    curved = (cf or vf).curvature
    if curved:
        seg = np.ascontiguousarray(bed.lam_kappa_segments, dtype=float)
        curvature = K.curvature_term(bed_arr[0], seg, K.lam_kappa_cumulative(bed_arr[0], seg))
    else:
        curvature = K.curvature_term()
    dr = sh.find_effect(effects, Drag)
    h_scale = float(np.max(scene.release.thickness(np.linspace(scene.release.rear, scene.release.front, 257))))
    drag = K.term("drag", (dr.c_over_eps, DRAG_H_MIN * max(h_scale, scene.release.height),
                           DRAG_FORMS[options.drag_form])
                  if dr is not None else None)
    visc, implicit = K.term("visc"), K.term("implicit")
    if options.mu > 0.0:
        form = VISCOSITY_FORMS[options.viscosity_form]
        if options.viscosity == "explicit":
            visc = K.term("visc", (options.mu, form))
        else:
            implicit = K.term("implicit", (options.mu, form))
    shock = K.term("shock", (options.shock_viscosity,) if options.shock_viscosity > 0.0 else None)
    wall = K.term("wall", (bed.start,) if options.top == "wall" else None)
    return Terms(bed_arr, pressure, coulomb, variable, curvature, drag, visc, implicit, shock, wall)


def initial_mesh(scene, cells: int):
    """The initial mesh, Eqs. (6)-(8): ``cells + 1`` boundaries spanning the release uniformly, exact cell
    masses from the release, ``h = mass / length``, velocities the release velocity.

    Returns ``(xi, mass, h, u)``.
    """
    rel = scene.release
    rear, front = (float(rel.s_nodes[0]), float(rel.s_nodes[-1])) if rel.shape == "profile" else (rel.rear, rel.front)
    xi = np.linspace(rear, front, cells + 1)
    mass = np.ascontiguousarray(rel.cell_masses(xi), dtype=float)
    if np.any(mass < 0.0) or not np.all(np.isfinite(mass)):
        raise sh.SolverError("the release gives a negative or non-finite cell mass", t=0.0)
    h = mass / np.diff(xi)
    u = np.full(cells + 1, float(rel.velocity))
    return xi, mass, h, u


def _number(key, value) -> float:
    if isinstance(value, bool):
        raise _option_error(key, f"must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise _option_error(key, f"must be a number, got {value!r}") from None


def _check_times(t_end, output_times):
    if t_end is not None:
        try:
            t_end = float(t_end)
        except (TypeError, ValueError):
            raise _option_error("t_end", f"must be a number, got {t_end!r}") from None
        if not (math.isfinite(t_end) and t_end > 0.0):
            raise _option_error("t_end", f"must be a finite positive time, got {t_end!r}")
    if output_times is not None:
        try:
            ot = np.asarray(output_times, dtype=float).ravel()
        except (TypeError, ValueError):
            raise _option_error("output_times", f"must be an array of times, got {output_times!r}") from None
        if ot.size == 0 or not np.all(np.isfinite(ot)) or np.any(ot < 0.0):
            raise _option_error("output_times", "must be a non-empty array of finite times >= 0")
        if np.any(np.diff(ot) <= 0.0):
            raise _option_error("output_times", "must increase strictly")
        if t_end is not None and ot[-1] > t_end * (1 + 1e-12):
            raise _option_error("output_times", f"time {ot[-1]:g} lies beyond t_end = {t_end:g}")
        output_times = ot
    return t_end, output_times


def time_limit(scene) -> float:
    """The safe upper bound on time when running to rest: 100, or 10 bed lengths of dimensionless time."""
    return max(100.0, 10.0 * scene.bed.end)


def step_limit(cells: int) -> int:
    """The step limit: generous against the explicit viscous limit, which needs ~ cells^2 steps."""
    return 2_000_000 + 40 * cells * cells


def default_pressure_form(viscosity_form) -> str:
    """The pressure form a viscosity form runs with unless told (``pressure_form=None``).

    ``"energy"`` with ``"dissipative"``, whose point is a scheme that cannot raise the mechanical energy:
    with Eq. (11)'s difference the pressure forces next to the margins do work on a moving pile, 0.21/cells
    of the energy in motion on F32's valley (stress_findings.md F32; the session-8 decision and its
    figures are in the F32 session-8 addendum). ``"paper"`` (Eq. (11)) with the paper's viscosity, the
    paper's scheme as published, and with ``"dissipative_h2"`` (kept for studies): with ``"energy"`` its
    front on the exact cap at mu = 0.1 dxi no longer converges monotonically (-1.1e-3 / +6.2e-3 / -2.9e-3 /
    -1.6e-3 at 50 / 100 / 200 / 400 cells, against -4.2e-3 / -2.2e-3 / -1.1e-3 / -5.4e-4)."""
    return "energy" if viscosity_form == "dissipative" else "paper"


def solve(scene, cells: int, t_end: float | None = None, output_times=None, mu: float = 0.02,
          cfl: float = 0.5, viscosity: str = "explicit", progress: bool = False,
          viscosity_form: str = "paper", pressure_form: str | None = None, k_form: str | None = None,
          shock_viscosity: float | None = None, friction_form: str | None = None, top: str = "open",
          drag_form: str | None = None) -> sh.Result:
    """Solve Eqs. (2)-(3) with the Lagrangian moving-mesh scheme of HSN89, Eqs. (6)-(13).

    See :func:`lagrangian.solve` for the parameters and the result.
    """
    wall0 = time.perf_counter()
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 2:
        raise _option_error("cells", f"must be an integer >= 2, got {cells!r}")
    cells = int(cells)
    if pressure_form is None:
        pressure_form = default_pressure_form(viscosity_form)
    opts = Options(_number("mu", mu), _number("cfl", cfl), viscosity, viscosity_form, pressure_form, k_form,
                   None if shock_viscosity is None else _number("shock_viscosity", shock_viscosity), friction_form,
                   top, drag_form)
    if t_end is None and scene.run.t_end is not None:
        t_end = scene.run.t_end
    t_end, output_times = _check_times(t_end, output_times)
    to_rest = t_end is None
    t_goal = time_limit(scene) if to_rest else t_end
    if output_times is None:
        if to_rest:
            n_out = int(math.floor(t_goal / REST_OUTPUT_SPACING + 1e-9)) + 1
            output_times = REST_OUTPUT_SPACING * np.arange(n_out)
        else:
            output_times = np.linspace(0.0, t_end, DEFAULT_OUTPUTS)
    targets = [float(t) for t in output_times if t <= t_goal]

    effects = sh.build_effects(scene)
    terms = build_terms(scene, opts, effects)
    bed_s, bed_z = terms.bed
    xi, mass, h, u = initial_mesh(scene, cells)
    moved = (u != 0.0).astype(np.int8)  # which boundaries have moved (for the static K of a deposit)
    n1 = cells + 1
    work = tuple(np.empty(n1) for _ in range(6))  # a, r, cz, unew, cp, dp
    fstate = np.zeros(K.N_FSTATE)
    fstate[K.F_DT_MIN] = np.inf
    istate = np.zeros(3, dtype=np.int64)
    max_steps = step_limit(cells)
    h_cap = COLLAPSE_THICKNESS * float(np.max(h))

    rec_t: list[float] = []
    rec: list[tuple] = []
    stop_time = None
    reason = "t_end reached"
    t_inviscid = None  # when the end game dropped the viscosity (Rest)

    def record(t, u_out):
        rec_t.append(t)
        rec.append((xi.copy(), h.copy(), u_out.copy()))

    def synchronized():
        """Boundary velocities at the current level: the half update (dt_prev / 2) of Eq. (11)."""
        dt_half = 0.5 * fstate[K.F_DT_PREV]
        if dt_half == 0.0:
            return u.copy()
        a, r, cz, out, cp, dp = work
        K.node_forces(xi, u, h, mass, moved, bed_s, bed_z, *terms.force_args(), a, r, cz, fstate[K.F_DT_PREV])
        K.wall_hold(xi, u, a, terms.wall)
        K.kick(xi, u, mass, a, r, dt_half, terms.implicit, out, cp, dp)
        K.bound_margins(out, h, cz, terms.pressure)
        K.wall_hold(xi, out, out, terms.wall)
        return out.copy()

    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=t_goal, unit="t", desc=f"lagrangian {scene.name} ({cells} cells)",
                   bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g} [{elapsed}<{remaining}]")
    try:
        queue = list(targets)
        if not queue or queue[-1] < t_goal:
            queue.append(t_goal)  # the end of the run (recorded only when it is an output time)
        out_set = set(targets)
        for target in queue:
            while True:
                t_before = fstate[K.F_T]
                status = K.advance(xi, u, mass, h, moved, fstate, istate, target, CHUNK_STEPS, True, opts.cfl,
                                   h_cap, bed_s, bed_z, *terms.kernel_args(), *work)
                if bar is not None:
                    bar.update(fstate[K.F_T] - t_before)
                if status == K.CHUNK:
                    if istate[K.I_STEPS] >= max_steps:
                        dl = np.diff(xi)
                        i = int(np.argmin(dl))
                        hint = ""
                        if opts.viscosity == "explicit" and opts.mu > 0.0:
                            # the explicit viscous limit dxi^2 / (2 mu) on the smallest cell: e.g. a cap's thin
                            # margin cell squeezed against the wall at the top (F38)
                            hint = ("; where the explicit viscosity's step limit, of order dxi^2 / (2 mu), binds "
                                    "there, viscosity='implicit' lifts it")
                        raise sh.SolverError(f"step limit of {max_steps} steps reached (dt_min = "
                                             f"{fstate[K.F_DT_MIN]:.3g}; the smallest cell is cell {i} of {cells}, "
                                             f"length {dl[i]:.3g}, at the place given{hint})", t=float(fstate[K.F_T]),
                                             xi=float(0.5 * (xi[i] + xi[i + 1])))
                    continue
                if status == K.INVISCID:
                    # the end game: a creep held back only by the artificial viscosity; go on without it
                    t_inviscid = float(fstate[K.F_T])
                    terms = replace(terms, visc=K.term("visc"), implicit=K.term("implicit"))
                    continue
                break
            if status == K.TANGLED:
                i = int(istate[K.I_WHERE])
                raise sh.SolverError(f"boundaries crossed (tangled mesh: cell {i} of {cells} collapsed, its length "
                                     f"<= 0 or its thickness > {COLLAPSE_THICKNESS:g} x the release's; "
                                     f"a shock with too little viscosity, mu = {opts.mu:g}?)",
                                     t=float(fstate[K.F_T]), xi=float(0.5 * (xi[i] + xi[i + 1])))
            if status == K.NONFINITE:
                j = int(istate[K.I_WHERE])
                raise sh.SolverError("non-finite velocity or time step", t=float(fstate[K.F_T]),
                                     xi=float(xi[j]) if j >= 0 else None)
            if status == K.AT_REST:
                stop_time = float(fstate[K.F_T_REST])
                reason = "at rest"
                if fstate[K.F_U_RESIDUAL] > 0.0:
                    reason = (f"at rest (a fixed point of the scheme: velocities <= {fstate[K.F_U_RESIDUAL]:.2g} "
                              "that move no boundary in floating point)")
                elif fstate[K.F_U_CREEP] > 0.0:
                    reason = (f"at rest (the end game: a creep of velocities <= {fstate[K.F_U_CREEP]:.2g}, below what "
                              "friction stops in one update, on a deposit held by static friction)")
                if t_inviscid is not None:
                    reason += (f"; the end game dropped the artificial viscosity at t = {t_inviscid:.6g} (a creep "
                               "that static friction did not hold, held back only by the viscosity)")
                break
            # REACHED
            if target in out_set:
                record(target, synchronized())
        if bar is not None and stop_time is not None:
            bar.update(max(0.0, t_goal - bar.n))
    finally:
        if bar is not None:
            bar.close()

    if stop_time is not None:
        # from the rest time on the mesh does not move: outputs at or after it hold the rest state, u = 0
        rest_u = np.zeros(n1)
        while rec_t and rec_t[-1] >= stop_time:
            rec_t.pop()
            rec.pop()
        if to_rest:
            record(stop_time, rest_u)
        else:
            for tt in targets:
                if tt >= stop_time:
                    record(tt, rest_u)
    elif to_rest:
        reason = "time limit reached before rest"

    return _result(cells, opts, effects, rec_t, rec, stop_time, reason, fstate, istate, u,
                   time.perf_counter() - wall0, t_goal, mass, t_inviscid)


def _result(cells, opts, effects, rec_t, rec, stop_time, reason, fstate, istate, u_half, seconds,
            t_goal, cell_mass, t_inviscid=None) -> sh.Result:
    t = np.array(rec_t, dtype=float)
    xs = np.array([r[0] for r in rec])
    hs = np.array([r[1] for r in rec])
    us = np.array([r[2] for r in rec])
    x_c = 0.5 * (xs[:, 1:] + xs[:, :-1])
    u_c = 0.5 * (us[:, 1:] + us[:, :-1])
    mass = np.sum(hs * np.diff(xs, axis=1), axis=1)
    steps = int(istate[K.I_STEPS])
    info = {
        "steps": steps,
        "dt_min": float(fstate[K.F_DT_MIN]) if steps else None,
        "dt_max": float(fstate[K.F_DT_MAX]) if steps else None,
        "dt_mean": float(fstate[K.F_DT_SUM] / steps) if steps else None,
        "mu": opts.mu,
        "cfl": opts.cfl,
        "viscosity": opts.viscosity,
        "viscosity_form": opts.viscosity_form,
        "pressure_form": opts.pressure_form,
        "k_form": opts.k_form,
        "shock_viscosity": opts.shock_viscosity,
        "friction_form": opts.friction_form,
        "top": opts.top,
        "drag_form": opts.drag_form,
        "reason": reason,
        "t_limit": t_goal,
        "effects": [e.describe() for e in effects],
        "edges": xs,
        "u_edges": us,
        "nodal_masses": K.nodal_masses_np(cell_mass),
        "xi_boundaries": xs[-1].copy(),
        "u_boundaries": us[-1].copy(),
        "u_half_step": u_half.copy(),
        "rest_residual_u": float(fstate[K.F_U_RESIDUAL]),
        "rest_creep_u": float(fstate[K.F_U_CREEP]),
        "endgame_updates": int(fstate[K.F_ENDGAME]),
        "inviscid_from": t_inviscid,
    }
    return sh.Result(t=t, x=x_c, h=hs, u=u_c, front=xs[:, -1].copy(), rear=xs[:, 0].copy(), mass=mass,
                     seconds=seconds, solver="lagrangian", cells=cells, stop_time=stop_time, info=info)

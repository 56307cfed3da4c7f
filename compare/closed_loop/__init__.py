"""Closed-loop verification: a SAS designed on the linear model, flown and measured in JSBSim.

* :mod:`.modes` -- closed-loop modes three ways: the analytic closed loop; JSBSim's
  linearization of the SAS aircraft (loops open: the airframe as written) closed with the
  FCS read back from the XML; and ERA on the free response of closed-loop JSBSim doublets,
  the independent check of the FCS as JSBSim executes it (wiring, signs, switches, filter
  discretization, the loop's timing inside the frame).
* :mod:`.time` -- closed-loop steps and doublets against the linear closed loop (the
  open-loop NRMSE classes).
* :mod:`.frequency` -- broken-loop frequency responses: a multisine injected at the loop
  break with the loops closed, H1 of the returned signal over the break signal,
  L = -Y/U, against the linear loop transfer function; gain and phase margins and
  crossovers from both.
* :mod:`.job` -- the ``rq4-verify sas`` job: design, write, verify; checks and the result.

The analytic reference carries the loop delay JSBSim's integrator implies
(:func:`rq4verify.nonlinear.sas.loop_delay_s`: half a frame with Euler body rates, none
with Adams-Bashforth), as a Pade approximant in state space and exactly in frequency.
"""

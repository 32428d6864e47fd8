"""The minimal JSBSim aircraft the JSBSim checks fly an exported aerosens section in.

A rectangular wing of the given chord and span (its metrics), AERORP at the CG, a point mass,
no ground reactions, no propulsion; its <aerodynamics> is the exported file and, for a lag
model, its lag states are the exported <system> beside it.
"""

import contextlib
import os
import shutil
import sys
import tempfile

import jsbsim

AIRCRAFT = """<?xml version="1.0"?>
<fdm_config name="section" version="2.0" release="ALPHA">
  <metrics>
    <wingarea unit="FT2"> {area} </wingarea>
    <wingspan unit="FT"> {span} </wingspan>
    <chord unit="FT"> {chord} </chord>
    <htailarea unit="FT2"> 0 </htailarea>
    <htailarm unit="FT"> 0 </htailarm>
    <vtailarea unit="FT2"> 0 </vtailarea>
    <vtailarm unit="FT"> 0 </vtailarm>
    <location name="AERORP" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>
  <mass_balance>
    <ixx unit="SLUG*FT2"> 200 </ixx>
    <iyy unit="SLUG*FT2"> 200 </iyy>
    <izz unit="SLUG*FT2"> 200 </izz>
    <emptywt unit="LBS"> 500 </emptywt>
    <location name="CG" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>
  <ground_reactions/>
  <propulsion/>
  <aerodynamics file="aero"/>
</fdm_config>
"""


@contextlib.contextmanager
def aircraft(aero_xml, chord, span, system_xml=None):
    """A JSBSim root folder holding the aircraft "section" around aero_xml (and system_xml,
    included as a <system>), removed afterwards."""
    root = tempfile.mkdtemp(prefix="aerosens_jsbsim_")
    try:
        folder = os.path.join(root, "aircraft", "section")
        os.makedirs(folder)
        shutil.copy(aero_xml, os.path.join(folder, "aero.xml"))
        text = AIRCRAFT.format(area=chord * span, span=span, chord=chord)
        if system_xml is not None:
            system = os.path.splitext(os.path.basename(system_xml))[0]
            shutil.copy(system_xml, os.path.join(folder, system + ".xml"))
            text = text.replace(
                '<aerodynamics file="aero"/>',
                '<system file="{}"/>\n  <aerodynamics file="aero"/>'.format(system),
            )
        with open(os.path.join(folder, "section.xml"), "w") as f:
            f.write(text)
        yield root
    finally:
        shutil.rmtree(root)


def load(root, dt=None):
    """A JSBSim executive with the aircraft of root loaded, at the time step dt if given (set
    before the model loads: each filter takes its time step when it is built)."""
    fdm = jsbsim.FGFDMExec(root)
    fdm.set_debug_level(0)
    if dt is not None:
        fdm.set_dt(dt)
    if not fdm.load_model("section"):
        sys.exit("JSBSim could not load the aircraft")
    return fdm

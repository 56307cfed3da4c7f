<?xml version="1.0" encoding="utf-8"?>
<fdm_config name="rq4a" version="2.0" release="PRODUCTION">
  <fileheader>
    <author>rq4-verify aircraft_xml (generated)</author>
    <filecreationdate>2000-01-01</filecreationdate>
    <version>1</version>
    <description>Northrop Grumman RQ-4A Global Hawk: linear-derivative model generated from the aircraft data file; see aircraft_xml/writer.py</description>
    <note>Do not edit: regenerate with 'rq4-verify xml --out DIR'.</note>
  </fileheader>
  <planet name="non-rotating-sphere">
    <description>Non-rotating sphere of 1000 Earth radii, J2 = 0, GM = g0 R^2 (g = 9.80665 m/s^2 at sea level)</description>
    <semimajor_axis unit="M">6378137000.0</semimajor_axis>
    <semiminor_axis unit="M">6378137000.0</semiminor_axis>
    <rotation_rate unit="RAD/SEC">0.0</rotation_rate>
    <GM unit="FT3/SEC2">1.4088458419742343e+22</GM>
    <J2>0.0</J2>
  </planet>
  <metrics>
    <wingarea unit="FT2">523.9871590854292</wingarea>
    <wingspan unit="FT">116.20734908136482</wingspan>
    <chord unit="FT">4.855643044619422</chord>
    <location name="AERORP" unit="M">
      <x>0.0</x>
      <y>0.0</y>
      <z>0.0</z>
    </location>
    <location name="EYEPOINT" unit="M">
      <x>0.0</x>
      <y>0.0</y>
      <z>0.0</z>
    </location>
    <location name="VRP" unit="M">
      <x>0.0</x>
      <y>0.0</y>
      <z>0.0</z>
    </location>
  </metrics>
  <mass_balance negated_crossproduct_inertia="false">
    <ixx unit="SLUG*FT2">124579.40994797504</ixx>
    <iyy unit="SLUG*FT2">33534.000679040146</iyy>
    <izz unit="SLUG*FT2">155266.42073080494</izz>
    <ixy unit="SLUG*FT2">0.0</ixy>
    <ixz unit="SLUG*FT2">-1224.3531678002603</ixz>
    <iyz unit="SLUG*FT2">0.0</iyz>
    <emptywt unit="LBS">20668.337079832272</emptywt>
    <location name="CG" unit="M">
      <x>0.0</x>
      <y>0.0</y>
      <z>0.0</z>
    </location>
  </mass_balance>
  <ground_reactions>
    <contact type="BOGEY" name="NOSE">
      <location unit="M">
        <x>-2.855266594546043</x>
        <y>0.0</y>
        <z>-1.184</z>
      </location>
      <static_friction>0.8</static_friction>
      <dynamic_friction>0.5</dynamic_friction>
      <rolling_friction>0.02</rolling_friction>
      <spring_coeff unit="LBS/FT">10641.400577589322</spring_coeff>
      <damping_coeff unit="LBS/FT/SEC">826.797790480257</damping_coeff>
      <max_steer unit="DEG">0.0</max_steer>
      <brake_group>NONE</brake_group>
      <retractable>0</retractable>
    </contact>
    <contact type="BOGEY" name="LEFT_MAIN">
      <location unit="M">
        <x>0.31725184383844923</x>
        <y>-5.313</y>
        <z>-1.184</z>
      </location>
      <static_friction>0.8</static_friction>
      <dynamic_friction>0.5</dynamic_friction>
      <rolling_friction>0.02</rolling_friction>
      <spring_coeff unit="LBS/FT">47886.302599151946</spring_coeff>
      <damping_coeff unit="LBS/FT/SEC">3720.590057161157</damping_coeff>
      <max_steer unit="DEG">0.0</max_steer>
      <brake_group>NONE</brake_group>
      <retractable>0</retractable>
    </contact>
    <contact type="BOGEY" name="RIGHT_MAIN">
      <location unit="M">
        <x>0.31725184383844923</x>
        <y>5.313</y>
        <z>-1.184</z>
      </location>
      <static_friction>0.8</static_friction>
      <dynamic_friction>0.5</dynamic_friction>
      <rolling_friction>0.02</rolling_friction>
      <spring_coeff unit="LBS/FT">47886.302599151946</spring_coeff>
      <damping_coeff unit="LBS/FT/SEC">3720.590057161157</damping_coeff>
      <max_steer unit="DEG">0.0</max_steer>
      <brake_group>NONE</brake_group>
      <retractable>0</retractable>
    </contact>
  </ground_reactions>
  <propulsion>
    <engine file="rq4a_engine">
      <thruster file="direct">
        <location unit="M">
          <x>0.0</x>
          <y>0.0</y>
          <z>1.2768627450980392</z>
        </location>
        <orient unit="DEG">
          <roll>0.0</roll>
          <pitch>0.0</pitch>
          <yaw>0.0</yaw>
        </orient>
      </thruster>
    </engine>
  </propulsion>
  <flight_control name="rq4a FCS">
    <channel name="Pitch">
      <summer name="fcs/elevator-cmd-sum-norm">
        <input>fcs/elevator-cmd-norm</input>
        <input>fcs/pitch-trim-cmd-norm</input>
        <clipto>
          <min>-1.0</min>
          <max>1.0</max>
        </clipto>
      </summer>
      <pure_gain name="fcs/elevator-cmd-rad">
        <input>fcs/elevator-cmd-sum-norm</input>
        <gain>0.3490658503988659</gain>
        <output>fcs/elevator-pos-rad</output>
      </pure_gain>
    </channel>
    <channel name="Roll">
      <summer name="fcs/aileron-cmd-sum-norm">
        <input>fcs/aileron-cmd-norm</input>
        <input>fcs/roll-trim-cmd-norm</input>
        <clipto>
          <min>-1.0</min>
          <max>1.0</max>
        </clipto>
      </summer>
      <pure_gain name="fcs/aileron-cmd-rad">
        <input>fcs/aileron-cmd-sum-norm</input>
        <gain>0.3490658503988659</gain>
        <output>fcs/aileron-pos-rad</output>
      </pure_gain>
    </channel>
    <channel name="Yaw">
      <summer name="fcs/rudder-cmd-sum-norm">
        <input>fcs/rudder-cmd-norm</input>
        <input>fcs/yaw-trim-cmd-norm</input>
        <clipto>
          <min>-1.0</min>
          <max>1.0</max>
        </clipto>
      </summer>
      <pure_gain name="fcs/rudder-cmd-rad">
        <input>fcs/rudder-cmd-sum-norm</input>
        <gain>0.4363323129985824</gain>
        <output>fcs/rudder-pos-rad</output>
      </pure_gain>
    </channel>
    <channel name="Throttle">
      <fcs_function name="fcs/throttle-lapse-factor">
        <function>
          <description>(V/V_ref)^n_V (rho/rho_SL)^n_rho</description>
          <product>
            <pow>
              <max>
                <quotient>
                  <property>velocities/vt-fps</property>
                  <value>540.0991542723826</value>
                </quotient>
                <value>0.01</value>
              </max>
              <value>0.03846153846153855</value>
            </pow>
            <pow>
              <quotient>
                <property>atmosphere/rho-slugs_ft3</property>
                <value>0.0023768924418420766</value>
              </quotient>
              <value>0.7</value>
            </pow>
          </product>
        </function>
      </fcs_function>
      <fcs_function name="fcs/throttle-pos-computed-norm">
        <function>
          <product>
            <property>fcs/throttle-cmd-norm</property>
            <property>fcs/throttle-lapse-factor</property>
          </product>
        </function>
        <output>fcs/throttle-pos-norm</output>
      </fcs_function>
    </channel>
  </flight_control>
  <aerodynamics>
    <function name="aero/ps-aero-rad_sec">
      <description>Stability-axis roll rate relative to the air p cos(alpha) + r sin(alpha) [rad/s]</description>
      <sum>
        <product>
          <property>velocities/p-aero-rad_sec</property>
          <cos>
            <property>aero/alpha-rad</property>
          </cos>
        </product>
        <product>
          <property>velocities/r-aero-rad_sec</property>
          <sin>
            <property>aero/alpha-rad</property>
          </sin>
        </product>
      </sum>
    </function>
    <function name="aero/rs-aero-rad_sec">
      <description>Stability-axis yaw rate relative to the air r cos(alpha) - p sin(alpha) [rad/s]</description>
      <difference>
        <product>
          <property>velocities/r-aero-rad_sec</property>
          <cos>
            <property>aero/alpha-rad</property>
          </cos>
        </product>
        <product>
          <property>velocities/p-aero-rad_sec</property>
          <sin>
            <property>aero/alpha-rad</property>
          </sin>
        </product>
      </difference>
    </function>
    <axis name="DRAG">
      <function name="aero/coefficient/CD_ref">
        <description>Drag at the reference condition</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <value>0.026</value>
        </product>
      </function>
      <function name="aero/coefficient/CD_alpha">
        <description>Drag due to alpha - alpha_ref [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <difference>
            <property>aero/alpha-rad</property>
            <value>0.0</value>
          </difference>
          <value>0.036</value>
        </product>
      </function>
      <function name="aero/coefficient/CD_u">
        <description>Drag due to u_hat = V/V_ref - 1</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <difference>
            <quotient>
              <property>velocities/vt-fps</property>
              <value>540.0991542723826</value>
            </quotient>
            <value>1.0</value>
          </difference>
          <value>0.053</value>
        </product>
      </function>
      <function name="aero/coefficient/CD_de">
        <description>Drag due to elevator [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>fcs/elevator-pos-rad</property>
          <value>0.022</value>
        </product>
      </function>
    </axis>
    <axis name="SIDE">
      <function name="aero/coefficient/CY_beta">
        <description>Side force due to beta [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/beta-rad</property>
          <value>-0.296</value>
        </product>
      </function>
      <function name="aero/coefficient/CY_p">
        <description>Side force due to stability-axis p b/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <product>
            <property>aero/ps-aero-rad_sec</property>
            <property>aero/bi2vel</property>
          </product>
          <value>0.0</value>
        </product>
      </function>
      <function name="aero/coefficient/CY_r">
        <description>Side force due to stability-axis r b/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <product>
            <property>aero/rs-aero-rad_sec</property>
            <property>aero/bi2vel</property>
          </product>
          <value>0.088</value>
        </product>
      </function>
      <function name="aero/coefficient/CY_da">
        <description>Side force due to aileron [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>fcs/aileron-pos-rad</property>
          <value>0.0</value>
        </product>
      </function>
      <function name="aero/coefficient/CY_dr">
        <description>Side force due to rudder [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>fcs/rudder-pos-rad</property>
          <value>-0.117</value>
        </product>
      </function>
      <function name="aero/coefficient/SIDE_CD_beta">
        <description>Wind-axis side force CD beta: makes the body side force CY q S (Y_b = SIDE cos(beta) - D sin(beta))</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/beta-rad</property>
          <sum>
            <value>0.026</value>
            <product>
              <difference>
                <property>aero/alpha-rad</property>
                <value>0.0</value>
              </difference>
              <value>0.036</value>
            </product>
            <product>
              <difference>
                <quotient>
                  <property>velocities/vt-fps</property>
                  <value>540.0991542723826</value>
                </quotient>
                <value>1.0</value>
              </difference>
              <value>0.053</value>
            </product>
            <product>
              <property>fcs/elevator-pos-rad</property>
              <value>0.022</value>
            </product>
          </sum>
        </product>
      </function>
    </axis>
    <axis name="LIFT">
      <function name="aero/coefficient/CL_ref">
        <description>Lift at the reference condition</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <value>0.1540475358859827</value>
        </product>
      </function>
      <function name="aero/coefficient/CL_alpha">
        <description>Lift due to alpha - alpha_ref [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <difference>
            <property>aero/alpha-rad</property>
            <value>0.0</value>
          </difference>
          <value>6.578</value>
        </product>
      </function>
      <function name="aero/coefficient/CL_u">
        <description>Lift due to u_hat = V/V_ref - 1</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <difference>
            <quotient>
              <property>velocities/vt-fps</property>
              <value>540.0991542723826</value>
            </quotient>
            <value>1.0</value>
          </difference>
          <value>0.213</value>
        </product>
      </function>
      <function name="aero/coefficient/CL_alphadot">
        <description>Lift due to alphadot cbar/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <product>
            <property>aero/alphadot-rad_sec</property>
            <property>aero/ci2vel</property>
          </product>
          <value>0.463</value>
        </product>
      </function>
      <function name="aero/coefficient/CL_q">
        <description>Lift due to q cbar/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <product>
            <property>velocities/q-aero-rad_sec</property>
            <property>aero/ci2vel</property>
          </product>
          <value>9.031</value>
        </product>
      </function>
      <function name="aero/coefficient/CL_de">
        <description>Lift due to elevator [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>fcs/elevator-pos-rad</property>
          <value>0.161</value>
        </product>
      </function>
    </axis>
    <axis name="ROLL" frame="STABILITY">
      <function name="aero/coefficient/Cl_beta">
        <description>Stability-axis rolling moment due to beta [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>aero/beta-rad</property>
          <value>-0.022</value>
        </product>
      </function>
      <function name="aero/coefficient/Cl_p">
        <description>Stability-axis rolling moment due to p b/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <product>
            <property>aero/ps-aero-rad_sec</property>
            <property>aero/bi2vel</property>
          </product>
          <value>-0.567</value>
        </product>
      </function>
      <function name="aero/coefficient/Cl_r">
        <description>Stability-axis rolling moment due to r b/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <product>
            <property>aero/rs-aero-rad_sec</property>
            <property>aero/bi2vel</property>
          </product>
          <value>0.056</value>
        </product>
      </function>
      <function name="aero/coefficient/Cl_da">
        <description>Stability-axis rolling moment due to aileron [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>fcs/aileron-pos-rad</property>
          <value>0.262</value>
        </product>
      </function>
      <function name="aero/coefficient/Cl_dr">
        <description>Stability-axis rolling moment due to rudder [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>fcs/rudder-pos-rad</property>
          <value>-0.004</value>
        </product>
      </function>
    </axis>
    <axis name="PITCH" frame="STABILITY">
      <function name="aero/coefficient/Cm0">
        <description>Pitching moment anchor -CmT_ref (trims the thrust moment at the reference)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <value>0.02243137254901961</value>
        </product>
      </function>
      <function name="aero/coefficient/Cm_alpha">
        <description>Pitching moment due to alpha - alpha_ref [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <difference>
            <property>aero/alpha-rad</property>
            <value>0.0</value>
          </difference>
          <value>-2.701</value>
        </product>
      </function>
      <function name="aero/coefficient/Cm_u">
        <description>Pitching moment due to u_hat = V/V_ref - 1</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <difference>
            <quotient>
              <property>velocities/vt-fps</property>
              <value>540.0991542723826</value>
            </quotient>
            <value>1.0</value>
          </difference>
          <value>0.063</value>
        </product>
      </function>
      <function name="aero/coefficient/Cm_alphadot">
        <description>Pitching moment due to alphadot cbar/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <product>
            <property>aero/alphadot-rad_sec</property>
            <property>aero/ci2vel</property>
          </product>
          <value>-1.9</value>
        </product>
      </function>
      <function name="aero/coefficient/Cm_q">
        <description>Pitching moment due to q cbar/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <product>
            <property>velocities/q-aero-rad_sec</property>
            <property>aero/ci2vel</property>
          </product>
          <value>-13.777</value>
        </product>
      </function>
      <function name="aero/coefficient/Cm_de">
        <description>Pitching moment due to elevator [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <property>fcs/elevator-pos-rad</property>
          <value>-0.661</value>
        </product>
      </function>
    </axis>
    <axis name="YAW" frame="STABILITY">
      <function name="aero/coefficient/Cn_beta">
        <description>Stability-axis yawing moment due to beta (aerodynamic Cn_beta + thrust CnT_beta) [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>aero/beta-rad</property>
          <value>0.007</value>
        </product>
      </function>
      <function name="aero/coefficient/Cn_p">
        <description>Stability-axis yawing moment due to p b/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <product>
            <property>aero/ps-aero-rad_sec</property>
            <property>aero/bi2vel</property>
          </product>
          <value>-0.022</value>
        </product>
      </function>
      <function name="aero/coefficient/Cn_r">
        <description>Stability-axis yawing moment due to r b/(2V)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <product>
            <property>aero/rs-aero-rad_sec</property>
            <property>aero/bi2vel</property>
          </product>
          <value>-0.018</value>
        </product>
      </function>
      <function name="aero/coefficient/Cn_da">
        <description>Stability-axis yawing moment due to aileron [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>fcs/aileron-pos-rad</property>
          <value>-0.001</value>
        </product>
      </function>
      <function name="aero/coefficient/Cn_dr">
        <description>Stability-axis yawing moment due to rudder [1/rad]</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>fcs/rudder-pos-rad</property>
          <value>0.02</value>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>

<ServerManagerConfiguration>
  <!-- HSS soft-tissue model on tetrahedral meshes. -->
  <ProxyGroup name="filters">
    <SourceProxy name="HSSTissueModel" class="vtkHSSTissueModel" label="HSS Tissue Model">
      <Documentation
        short_help="Deforms a tetrahedral mesh with the HSS soft-tissue model."
        long_help="Advances a tetrahedral soft-tissue model (distance, volume and area energies) from its rest shape for a number of time steps, with XPBD, implicit Euler or Verlet integration.">
        The input is the rest shape, in SI units, made of tetrahedra. An
        optional uint8 point array Fixed (non-zero: the vertex never moves)
        pins vertices, and an optional 3-component point array
        ExternalForce (N) loads them. Every execution starts again from
        rest. The output is the deformed mesh with the point arrays
        Displacement (m), Velocity (m/s) and ElasticForce (N), and the field
        data PotentialEnergy and KineticEnergy (J). A mesh without
        tetrahedra, an unknown integrator or a time step that is not
        finite and positive gives an error naming the problem.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkUnstructuredGrid" />
        </DataTypeDomain>
        <Documentation>The tetrahedral mesh in its rest shape (SI units), e.g. from HSS TetGen Mesher.</Documentation>
      </InputProperty>

      <DoubleVectorProperty name="Density" command="SetDensity" number_of_elements="1"
        default_values="1050">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Tissue density in kg/m^3; gives the vertex masses.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DistanceStiffness" command="SetDistanceStiffness"
        number_of_elements="1" default_values="3000">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Stiffness of the edge-length energy in Pa.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="VolumeStiffness" command="SetVolumeStiffness"
        number_of_elements="1" default_values="30000">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Stiffness of the tetrahedron-volume energy in Pa.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="AreaStiffness" command="SetAreaStiffness"
        number_of_elements="1" default_values="1000">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Stiffness of the face-area energy in Pa.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Damping" command="SetDamping" number_of_elements="1"
        default_values="5">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Velocity damping in 1/s.</Documentation>
      </DoubleVectorProperty>

      <StringVectorProperty name="Integrator" command="SetIntegrator" number_of_elements="1"
        default_values="xpbd">
        <StringListDomain name="list">
          <String value="xpbd" />
          <String value="implicit" />
          <String value="verlet" />
        </StringListDomain>
        <Documentation>Time integration: xpbd (extended position-based dynamics), implicit (implicit Euler) or verlet (explicit Verlet).</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="Iterations" command="SetIterations" number_of_elements="1"
        default_values="10">
        <IntRangeDomain name="range" min="1" max="10000" />
        <Documentation>Solver iterations per time step: the constraint iterations of xpbd; implicit allows five times this many conjugate-gradient iterations; verlet does not use it.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="TimeStep" command="SetTimeStep" number_of_elements="1"
        default_values="0.001">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Time step in seconds; must be above 0.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfSteps" command="SetNumberOfSteps" number_of_elements="1"
        default_values="1">
        <IntRangeDomain name="range" min="0" max="1000000" />
        <Documentation>Time steps advanced from rest by each execution; 0 outputs the rest shape.</Documentation>
      </IntVectorProperty>

      <PropertyGroup label="Material">
        <Property name="Density" />
        <Property name="DistanceStiffness" />
        <Property name="VolumeStiffness" />
        <Property name="AreaStiffness" />
        <Property name="Damping" />
      </PropertyGroup>
      <PropertyGroup label="Integration">
        <Property name="Integrator" />
        <Property name="Iterations" />
        <Property name="TimeStep" />
        <Property name="NumberOfSteps" />
      </PropertyGroup>
      <Hints>
        <ShowInMenu category="HSS" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>

<ServerManagerConfiguration>
  <!-- HSS collision response: organs deformed by a rigid tool, with the feedback force. -->
  <ProxyGroup name="filters">
    <SourceProxy name="HSSCollisionResponse" class="vtkHSSCollisionResponse"
      label="HSS Collision Response">
      <Documentation
        short_help="Soft-tissue collision response of tetrahedral organs to a rigid tool, with the feedback force."
        long_help="Runs the HSS simulation: the tool moves to where its input grid is, collisions with the organs are detected, backtracked and answered by a deformation response, and the force on the tool is computed and filtered for the device.">
        Every unstructured grid of tetrahedra connected to the Input port is
        an organ in its rest shape (SI units); organs after the first are
        attached to the first (a tumour on a kidney). An optional point
        array Fixed (non-zero: the vertex never moves) pins organ vertices.
        The Tool port takes the tool, a tetrahedral grid: each execution
        moves the simulated tool towards the centroid of that grid and
        advances Number Of Steps steps of Time Step seconds. The state is
        kept between executions; it is rebuilt when the settings or an
        input's topology change, or with Reset. The output is a multiblock
        dataset with one block per organ ("organ0", ...: the deformed grid
        with the point arrays Displacement in m and ContactForce in N) and a
        last block "tool"; its field data holds FeedbackForce and
        DeviceForce (N), Contacts, PenetrationAfter (m), Energy (J) and Time
        (s). Bad settings or inputs give an error naming the problem.
      </Documentation>
      <InputProperty name="Input" command="AddInputConnection"
        clean_command="RemoveAllInputs" multiple_input="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkUnstructuredGrid" />
        </DataTypeDomain>
        <Documentation>The organs: tetrahedral meshes in their rest shape; organ i is the i-th connection and organs after the first are attached to organ 0.</Documentation>
      </InputProperty>
      <InputProperty name="Tool" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkUnstructuredGrid" />
        </DataTypeDomain>
        <Documentation>The rigid tool, a tetrahedral mesh; the simulated tool follows this grid's centroid (move it with a Transform filter).</Documentation>
      </InputProperty>
      <InputProperty name="Contacts" command="SetInputConnection" port_index="2">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Hints>
          <Optional />
        </Hints>
        <Documentation>Optional: the contacts output of HSS Collision Detection run on the organs (in this filter's order, in their current shape) and then the tool. When set, a step uses these contacts instead of detecting its own; Number Of Steps must be 1.</Documentation>
      </InputProperty>

      <StringVectorProperty name="Deformation" command="SetDeformation" number_of_elements="1"
        default_values="contact">
        <StringListDomain name="list">
          <String value="penalty" />
          <String value="contact" />
          <String value="spring" />
        </StringListDomain>
        <Documentation>Deformation response: penalty (forces proportional to the penetration), contact (a linear complementarity problem solved by projected Gauss-Seidel) or spring (springs pulling contacts to the tool surface).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="Feedback" command="SetFeedback" number_of_elements="1"
        default_values="spring">
        <StringListDomain name="list">
          <String value="penalty" />
          <String value="deformable" />
          <String value="spring" />
        </StringListDomain>
        <Documentation>Feedback response, the force on the tool: penalty (from the penetration), deformable (from the tissue's contact forces) or spring (from springs at the contacts).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="Integrator" command="SetIntegrator" number_of_elements="1"
        default_values="xpbd">
        <StringListDomain name="list">
          <String value="xpbd" />
          <String value="implicit" />
          <String value="verlet" />
        </StringListDomain>
        <Documentation>Time integration of the tissue: xpbd (extended position-based dynamics), implicit (implicit Euler) or verlet (explicit Verlet).</Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty name="TissueStiffness" command="SetTissueStiffness"
        number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Distance stiffness of the tissue in Pa (the volume stiffness is ten times it, the area stiffness a third); 0 keeps the scene's.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ForceThreshold" command="SetForceThreshold"
        number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Largest force the haptic device renders, in N (the force filter maps the feedback force below it); 0 keeps the scene's.</Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="TimeStep" command="SetTimeStep" number_of_elements="1"
        default_values="0.001">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Time step in seconds; must be above 0.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfSteps" command="SetNumberOfSteps" number_of_elements="1"
        default_values="1">
        <IntRangeDomain name="range" min="0" max="1000000" />
        <Documentation>Time steps advanced by each execution.</Documentation>
      </IntVectorProperty>
      <Property name="Reset" command="Reset" panel_widget="command_button">
        <Documentation>Start again from the rest shapes at the next execution.</Documentation>
      </Property>

      <StringVectorProperty name="SceneFile" command="SetSceneFile" number_of_elements="1"
        default_values="" animateable="0">
        <FileListDomain name="files" />
        <Documentation>Optional JSON scene file whose settings are the defaults (its meshes are not loaded: the inputs are the meshes); empty uses the built-in defaults.</Documentation>
        <Hints>
          <FileChooser extensions="json" file_description="HSS scene files" />
        </Hints>
      </StringVectorProperty>
      <StringVectorProperty name="Parameters" command="SetParameter"
        clean_command="ClearParameters" repeat_command="1" number_of_elements_per_command="2"
        number_of_elements="0" panel_visibility="advanced">
        <Documentation>Further simulation settings as key-value pairs, with the scene file's keys, such as response.contact_iterations 10 or response.penalty_stiffness 200. They override the scene file and the Deformation, Feedback and Integrator choices; Tissue Stiffness and Force Threshold, when above 0, override them.</Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty name="FeedbackForce" command="GetFeedbackForce"
        number_of_elements="3" default_values="0 0 0" information_only="1">
        <SimpleDoubleInformationHelper />
        <Documentation>Raw force on the tool after the last execution (N).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="DeviceForce" command="GetDeviceForce"
        number_of_elements="3" default_values="0 0 0" information_only="1">
        <SimpleDoubleInformationHelper />
        <Documentation>Force sent to the device after the force filter, after the last execution (N).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfContacts" command="GetNumberOfContacts"
        information_only="1">
        <SimpleIntInformationHelper />
        <Documentation>Contacts between the tool and the organs in the last step.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SimulationTime" command="GetSimulationTime"
        information_only="1">
        <SimpleDoubleInformationHelper />
        <Documentation>Simulated time since the last rebuild or Reset (s).</Documentation>
      </DoubleVectorProperty>

      <PropertyGroup label="Response">
        <Property name="Deformation" />
        <Property name="Feedback" />
        <Property name="Integrator" />
      </PropertyGroup>
      <PropertyGroup label="Tissue and Device">
        <Property name="TissueStiffness" />
        <Property name="ForceThreshold" />
      </PropertyGroup>
      <PropertyGroup label="Time">
        <Property name="TimeStep" />
        <Property name="NumberOfSteps" />
        <Property name="Reset" />
      </PropertyGroup>
      <PropertyGroup label="Scene">
        <Property name="SceneFile" />
        <Property name="Parameters" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="HSS" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>

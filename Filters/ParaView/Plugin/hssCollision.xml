<ServerManagerConfiguration>
  <!-- HSS collision detection between tetrahedral meshes. -->
  <ProxyGroup name="filters">
    <SourceProxy name="HSSCollisionDetection" class="vtkHSSCollisionDetection"
      label="HSS Collision Detection">
      <Documentation
        short_help="Vertex-in-tetrahedron contacts between any number of tetrahedral meshes."
        long_help="Finds every vertex of one tetrahedral mesh that lies inside a tetrahedron of another (or of the same mesh, with Self Collision), with hierarchical spatial hashing, a uniform hash grid or brute force.">
        Every unstructured grid connected to the Input port is one object;
        its index is its connection order. The three methods give the same
        contacts. Output 0 holds one vertex per contact, with the point
        arrays VertexObject, VertexId, TetObject, TetId and Barycentric and
        the timings in field data. Output 1 holds the inputs, each with the
        point array Colliding and the cell array CollidingTet, ready to be
        coloured. Only tetrahedral cells are accepted; zero-volume
        tetrahedra are skipped with a warning. In a distributed run every
        process reads all of each input and tests only its share of the
        vertices, so all processes together find exactly the contacts of
        one process.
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
        <Documentation>The tetrahedral meshes (objects); object i is the i-th connection.</Documentation>
      </InputProperty>

      <IntVectorProperty name="Method" command="SetMethod" number_of_elements="1"
        default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Hierarchical" />
          <Entry value="1" text="Uniform" />
          <Entry value="2" text="Brute Force" />
        </EnumerationDomain>
        <Documentation>Broad phase. Hierarchical hashes each tetrahedron at a level that fits its size; Uniform uses one cell size for all; Brute Force tests every vertex against every tetrahedron (the reference).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="CellSize" command="SetCellSize" number_of_elements="1"
        default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Cell size of the Uniform grid; 0 uses the average edge length of all tetrahedra.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
            property="Method" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="TableSize" command="SetTableSize" number_of_elements="1"
        default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" />
        <Documentation>Hash table size per object, rounded up to a prime; 0 picks one near twice the number of entries.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SelfCollision" command="SetSelfCollision"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Also test each object's vertices against its own tetrahedra (never against the tetrahedra they belong to).</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="ObjectPairs" command="SetObjectPairs" number_of_elements="1"
        default_values="">
        <Documentation>Object-pair mask. Empty tests every pair of distinct objects; otherwise only the listed pairs, such as "0-1 0-2" (a self pair such as "1-1" turns self collision on for that object).</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="SurfaceOnly" command="SetSurfaceOnly" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Test only boundary-surface vertices (faster, approximate: a vertex deep inside another object is not reported).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Threaded" command="SetThreaded" number_of_elements="1"
        default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>Use several threads; the contacts do not depend on it.</Documentation>
      </IntVectorProperty>
      <IdTypeVectorProperty name="NumberOfContacts" command="GetNumberOfContacts"
        information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>Contacts found by the last execution (on this process).</Documentation>
      </IdTypeVectorProperty>

      <PropertyGroup label="Broad Phase">
        <Property name="Method" />
        <Property name="CellSize" />
        <Property name="TableSize" />
      </PropertyGroup>
      <PropertyGroup label="Object Pairs">
        <Property name="SelfCollision" />
        <Property name="ObjectPairs" />
        <Property name="SurfaceOnly" />
      </PropertyGroup>
      <PropertyGroup label="Execution">
        <Property name="Threaded" />
      </PropertyGroup>

      <OutputPort name="Contacts" index="0" />
      <OutputPort name="Colliding Objects" index="1" />
      <Hints>
        <ShowInMenu category="HSS" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>

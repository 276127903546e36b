<ServerManagerConfiguration>
  <!-- HSS cutting of tetrahedral tissue along a blade's path. -->
  <ProxyGroup name="filters">
    <SourceProxy name="HSSTissueCut" class="vtkHSSTissueCut" label="HSS Tissue Cut">
      <Documentation
        short_help="Cuts a tetrahedral mesh along the path of a blade."
        long_help="Cuts tetrahedral tissue along the surface a blade (a segment) sweeps over time: split mode splits the crossed tetrahedra and separates the sides, remove mode deletes them.">
        Input is the tissue (tetrahedra only, positively oriented; an
        optional point array Fixed marks held vertices). Blade is a polydata
        whose two-point lines are the cutting edge at successive instants.
        The output is the cut mesh with cell data OriginalCellId and CutFaces
        (bit k: the face opposite point k is a cut face), point data
        OriginalPointId and field data TetsBefore, TetsAfter, TetsSplit,
        TetsRemoved, VolumeBefore, VolumeAfter, MinDihedralDeg, Fragments,
        CutStepMs and TotalMs. Bad input (other cells, NaN, inverted or
        zero-volume tetrahedra, a blade with NaN or zero length) gives an
        error naming the problem and the input unchanged.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkUnstructuredGrid" />
        </DataTypeDomain>
        <Documentation>The tetrahedral tissue, in its rest shape.</Documentation>
      </InputProperty>
      <InputProperty name="Blade" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>The blade path: one two-point line per instant, in time order.</Documentation>
      </InputProperty>
      <IntVectorProperty name="Mode" command="SetMode" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Split" />
          <Entry value="1" text="Remove" />
        </EnumerationDomain>
        <Documentation>Split: crossed tetrahedra are split and the sides separate. Remove: crossed tetrahedra are deleted.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SnapFraction" command="SetSnapFraction" number_of_elements="1"
        default_values="0.25">
        <DoubleRangeDomain name="range" min="0" max="0.45" />
        <Documentation>A crossing closer than this fraction of its edge to a node goes through the node instead.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MinDihedralDeg" command="SetMinDihedralDeg" number_of_elements="1"
        default_values="3">
        <DoubleRangeDomain name="range" min="0" max="30" />
        <Documentation>No tetrahedron a split makes has a dihedral angle below this (degrees).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="RemoveFragments" command="SetRemoveFragments" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Remove pieces cut off from every fixed vertex (or from the largest piece); off keeps them.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="HSS" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>

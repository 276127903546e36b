<ServerManagerConfiguration>
  <!-- HSS meshing: INR label image reader, label surface, TetGen mesher. -->
  <ProxyGroup name="sources">
    <SourceProxy name="HSSINRReader" class="vtkHSSINRReader" label="HSS INR Label Image Reader">
      <Documentation
        short_help="Reads an INRIA image (.inr, .inr.gz) into image data."
        long_help="Reads INRIA images, plain or gzip-compressed, such as clinical CT label images, into vtkImageData.">
        The file starts with a text header (a multiple of 256 bytes) giving
        the voxel counts XDIM, YDIM, ZDIM, the components per voxel VDIM, the
        voxel TYPE and PIXSIZE, the byte order (CPU) and the voxel size VX,
        VY, VZ, followed by the raw voxels, x fastest. The spacing is the
        file's VX, VY, VZ as written (millimetres for CT label images); the
        origin is 0. Truncated files and malformed headers give an error that
        names the problem and an empty output.
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1"
        animateable="0" panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The INRIA image file to read (.inr or .inr.gz).</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="HeaderSize" command="GetHeaderSize" information_only="1">
        <SimpleIntInformationHelper />
        <Documentation>Size in bytes of the header found by the last read (a multiple of 256).</Documentation>
      </IntVectorProperty>
      <Hints>
        <ReaderFactory extensions="inr inr.gz" file_description="INRIA Label Image Files" />
        <ShowInMenu category="HSS" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>

  <ProxyGroup name="filters">
    <SourceProxy name="HSSLabelSurface" class="vtkHSSLabelSurface" label="HSS Label Surface">
      <Documentation
        short_help="Closed, outward-facing triangle surface of one label of a label image."
        long_help="Extracts one label of a label image as a closed, consistently oriented triangle surface, ready for HSS TetGen Mesher.">
        Steps: discrete flying edges on the label, windowed sinc smoothing,
        quadric decimation to the target point count, largest connected
        component, clean, triangles only, consistent outward normals. A label
        that is absent or a surface that is not closed gives an error and an
        empty output.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="point" number_of_components="1" />
        <Documentation>A label image (one scalar component), e.g. from HSS INR Label Image Reader.</Documentation>
      </InputProperty>
      <DoubleVectorProperty name="Label" command="SetLabel" number_of_elements="1" default_values="1">
        <DoubleRangeDomain name="range" />
        <Documentation>The label value to extract: the voxels equal to it.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SmoothingIterations" command="SetSmoothingIterations"
        number_of_elements="1" default_values="20">
        <IntRangeDomain name="range" min="0" max="10000" />
        <Documentation>Windowed sinc smoothing iterations; 0 turns smoothing off.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="PassBand" command="SetPassBand" number_of_elements="1"
        default_values="0.1">
        <DoubleRangeDomain name="range" min="0" max="2" />
        <Documentation>Windowed sinc pass band (0 to 2; smaller smooths more).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="TargetNumberOfPoints" command="SetTargetNumberOfPoints"
        number_of_elements="1" default_values="0">
        <IntRangeDomain name="range" min="0" />
        <Documentation>Number of surface points to decimate to (within a few percent); 0 turns decimation off.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="LargestComponentOnly" command="SetLargestComponentOnly"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Keep only the largest connected component of the surface.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Scale" command="SetScale" number_of_elements="1" default_values="1">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Factor applied to the output coordinates about the image frame's origin (0.001 turns millimetres into metres).</Documentation>
      </DoubleVectorProperty>
      <IdTypeVectorProperty name="NumberOfBoundaryEdges" command="GetNumberOfBoundaryEdges"
        information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>Boundary edges of the last output (0 when the surface is closed).</Documentation>
      </IdTypeVectorProperty>
      <PropertyGroup label="Label">
        <Property name="Label" />
      </PropertyGroup>
      <PropertyGroup label="Smoothing">
        <Property name="SmoothingIterations" />
        <Property name="PassBand" />
      </PropertyGroup>
      <PropertyGroup label="Decimation and Output">
        <Property name="TargetNumberOfPoints" />
        <Property name="LargestComponentOnly" />
        <Property name="Scale" />
      </PropertyGroup>
      <Hints>
        <ShowInMenu category="HSS" />
      </Hints>
    </SourceProxy>

    <SourceProxy name="HSSTetGenMesher" class="vtkHSSTetGenMesher" label="HSS TetGen Mesher">
      <Documentation
        short_help="Tetrahedral mesh of a closed triangle surface (TetGen)."
        long_help="Meshes the inside of a closed, manifold triangle surface with TetGen into VTK_TETRA cells of positive volume.">
        The input is first checked: triangles only, finite coordinates,
        closed and manifold; self-intersections are detected with TetGen's
        "d" switch. The meshing runs in a child process by default, so a
        TetGen crash becomes an error message instead of ending ParaView.
        Failures give an error naming the problem and an empty output.
        Equal inputs and settings give identical meshes.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>A closed, manifold triangle surface, e.g. from HSS Label Surface.</Documentation>
      </InputProperty>
      <DoubleVectorProperty name="RadiusEdgeRatio" command="SetRadiusEdgeRatio"
        number_of_elements="1" default_values="2.0">
        <DoubleRangeDomain name="range" min="0" max="10" />
        <Documentation>Radius-edge ratio bound of the quality refinement (TetGen "q"); 0 turns it off. Values above 1 terminate reliably.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MinDihedralAngle" command="SetMinDihedralAngle"
        number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" max="70" />
        <Documentation>Minimum dihedral angle in degrees asked of the quality refinement; 0 keeps TetGen's default.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaxTetVolume" command="SetMaxTetVolume"
        number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Maximum tetrahedron volume (TetGen "a") in the input's units cubed; 0 means no bound.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="TargetEdgeLength" command="SetTargetEdgeLength"
        number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>When above 0, bounds the volume by that of a regular tetrahedron of this edge length (the smaller of the two volume bounds wins).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="PreserveSurface" command="SetPreserveSurface"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Keep the input surface triangles unsplit (TetGen "Y").</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="CheckSelfIntersections" command="SetCheckSelfIntersections"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Run TetGen's self-intersection check before meshing.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="UseSubprocess" command="SetUseSubprocess"
        number_of_elements="1" default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>Mesh in a forked child process so that a TetGen crash cannot end ParaView; off is faster.</Documentation>
      </IntVectorProperty>
      <IdTypeVectorProperty name="NumberOfBoundaryEdges" command="GetNumberOfBoundaryEdges"
        information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>Boundary edges found by the last input check (0 for a closed surface).</Documentation>
      </IdTypeVectorProperty>
      <IdTypeVectorProperty name="NumberOfNonManifoldEdges" command="GetNumberOfNonManifoldEdges"
        information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>Edges used by more than two triangles, found by the last input check.</Documentation>
      </IdTypeVectorProperty>
      <IdTypeVectorProperty name="NumberOfIntersectingFaces" command="GetNumberOfIntersectingFaces"
        information_only="1">
        <SimpleIdTypeInformationHelper />
        <Documentation>Self-intersecting faces found by the last input check.</Documentation>
      </IdTypeVectorProperty>
      <PropertyGroup label="Quality">
        <Property name="RadiusEdgeRatio" />
        <Property name="MinDihedralAngle" />
      </PropertyGroup>
      <PropertyGroup label="Size">
        <Property name="MaxTetVolume" />
        <Property name="TargetEdgeLength" />
      </PropertyGroup>
      <PropertyGroup label="Surface and Safety">
        <Property name="PreserveSurface" />
        <Property name="CheckSelfIntersections" />
        <Property name="UseSubprocess" />
      </PropertyGroup>
      <Hints>
        <ShowInMenu category="HSS" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>

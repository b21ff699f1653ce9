<robot name="r"><link name="ground"/></robot>

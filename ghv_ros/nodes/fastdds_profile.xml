<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS participant defaults of every ghv_ros process (ghv_ros/nodes/executable.py,
     use_fastdds_profile; docs/design/dds_transport.md). Type propagation off: every process
     has the message types compiled in, so no participant has to ask a remote one for a type
     before it can match that one's endpoint. -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <participant profile_name="ghv_ros_participant" is_default_profile="true">
      <rtps>
        <propertiesPolicy>
          <properties>
            <property>
              <name>fastdds.type_propagation</name>
              <value>disabled</value>
            </property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>
  </profiles>
</dds>
